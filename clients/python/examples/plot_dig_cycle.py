#!/usr/bin/python3
"""plot_dig_cycle.py — one dig cycle of a shovel recording, plotted.

    python3 examples/plot_dig_cycle.py RECORDING.mcap [-o cycle.png] [--instance ID] [--cycle N]

Reads the MCAP file with fieldsim.mcap (pure Python; Debian has no MCAP
reader for Python), takes the shovel's state channel (a fieldsimd recording's
/fieldsim/<id>/state, or the one channel `fieldsim-model shovel simulate
--autopilot -T 100 -o run.mcap` writes), cuts out cycle N (default 1): from
the autopilot's N-th approach to the next, and draws
with Debian's python3-matplotlib (no display needed):
  - the bucket's path in the work-site frame {6} (x towards the face, height
    above the toe), coloured by autopilot phase;
  - hoist and crowd armature currents over the cycle, phases shaded;
  - the payload in the bucket.
Prints the cycle's figures as one JSON line: start and length (s), phase
durations (s), peak payload (kg), peak hoist and crowd currents (A).
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from fieldsim import mcap  # noqa: E402

PHASES = ["swing empty", "approach", "dig", "exit", "swing loaded", "dump"]


def shovel_states(path, instance=None):
    """The state records (dicts) of the shovel's state channel, in order."""
    chosen, rows = None, []
    for msg in mcap.read_messages(path):
        topic = msg.channel.topic
        if instance is not None and topic != "/fieldsim/%s/state" % instance:
            continue
        if chosen is None:
            rec = msg.json()
            if not isinstance(rec, dict) or "bucket_site" not in rec or "autopilot_phase" not in rec:
                continue
            chosen = msg.channel.id
        if msg.channel.id == chosen:
            rows.append(msg.json())
    if not rows:
        raise SystemExit("%s: no shovel state channel%s" % (
            path, "" if instance is None else " for instance %s" % instance))
    return rows


def cut_cycle(rows, n):
    """Rows of cycle n (1-based): from the autopilot's n-th approach to the
    next one (approach, dig, exit, swing loaded, dump, swing back empty)."""
    ph = [int(r["autopilot_phase"]) for r in rows]
    starts = [i for i in range(len(ph)) if ph[i] == 1 and (i == 0 or ph[i - 1] != 1)]
    if len(starts) < n + 1:
        raise SystemExit("%d approach(es) recorded: cycle %d needs %d" % (len(starts), n, n + 1))
    return rows[starts[n - 1]:starts[n] + 1]


def time_of(r):
    return r["sim_time"] if "sim_time" in r else r["t"]


def figures(cycle):
    t = [time_of(r) for r in cycle]
    out = {"start_s": t[0], "length_s": t[-1] - t[0], "phases_s": {},
           "payload_max_kg": max(r["payload"] for r in cycle),
           "hoist_current_max_A": max(abs(r["current"][1]) for r in cycle),
           "crowd_current_max_A": max(abs(r["current"][2]) for r in cycle)}
    for k in range(1, len(cycle)):
        name = PHASES[int(cycle[k - 1]["autopilot_phase"])]
        out["phases_s"][name] = out["phases_s"].get(name, 0.0) + t[k] - t[k - 1]
    return out


def plot(cycle, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = [time_of(r) - time_of(cycle[0]) for r in cycle]
    ph = [int(r["autopilot_phase"]) for r in cycle]
    fig, (ax0, ax1, ax2) = plt.subplots(3, 1, figsize=(8, 10))
    x = [r["bucket_site"][0] for r in cycle]
    h = [-r["bucket_site"][1] for r in cycle]  # y6 points down
    sc = ax0.scatter(x, h, c=ph, cmap="viridis", vmin=0, vmax=5, s=4)
    ax0.set_xlabel("x towards the face {6} [m]")
    ax0.set_ylabel("height above the toe [m]")
    ax0.set_title("bucket path, dig cycle")
    cb = fig.colorbar(sc, ax=ax0, ticks=range(6))
    cb.ax.set_yticklabels(PHASES)
    for ax in (ax1, ax2):  # phase bands
        start = 0
        for k in range(1, len(ph) + 1):
            if k == len(ph) or ph[k] != ph[start]:
                ax.axvspan(t[start], t[k - 1], color="C%d" % ph[start], alpha=0.12, lw=0)
                start = k
    ax1.plot(t, [r["current"][1] for r in cycle], label="hoist")
    ax1.plot(t, [r["current"][2] for r in cycle], label="crowd")
    ax1.set_ylabel("armature current [A]")
    ax1.legend()
    ax2.plot(t, [r["payload"] for r in cycle])
    ax2.set_ylabel("payload [kg]")
    ax2.set_xlabel("time into the cycle [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording")
    ap.add_argument("-o", "--output", default="dig_cycle.png")
    ap.add_argument("--instance")
    ap.add_argument("--cycle", type=int, default=1)
    a = ap.parse_args()
    cycle = cut_cycle(shovel_states(a.recording, a.instance), a.cycle)
    plot(cycle, a.output)
    print(json.dumps(figures(cycle), sort_keys=True))


if __name__ == "__main__":
    main()
