#!/usr/bin/env python3
"""The per-hop trace end to end: fieldsim-latency --hops FILE starts its
fieldsimd with --trace-hops FILE; every command the rig saw applied must be
in the trace exactly once, with its seven hop times in causal order
(receive <= dispatch <= mailbox <= step <= publish <= fanout <= write: each
is read on one CLOCK_MONOTONIC after the one before it happened), and the
rig's table must say that none was missing. Figures are not judged.

usage: test_latency_hops.py FIELDSIM_LATENCY FIELDSIMD
"""
import csv
import os
import subprocess
import sys
import tempfile

CLIENTS = [1, 3]
COMMANDS = 30


def main():
    rig, fieldsimd = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory(prefix="latency-hops.") as d:
        trace = os.path.join(d, "hops.csv")
        out = subprocess.run(
            [rig, "--ws", "--spawn", fieldsimd, "--clients", ",".join(map(str, CLIENTS)),
             "--commands", str(COMMANDS), "--publish-hz", "1000", "--hops", trace,
             # a loaded host can take over a second for a state: not a loss here
             "--timeout", "10",
             "--log-dir", d],
            capture_output=True, text=True, timeout=300)
        sys.stdout.write(out.stdout)
        sys.stderr.write(out.stderr)
        assert out.returncode == 0, f"rig exit {out.returncode}"
        with open(trace) as f:
            rows = list(csv.DictReader(f))
        hops = ["receive_ns", "dispatch_ns", "mailbox_ns", "step_ns", "publish_ns",
                "fanout_ns", "write_ns"]
        seen = set()
        for r in rows:
            key = (r["instance"], int(r["seq"]))
            assert key not in seen, f"{key} traced twice"
            seen.add(key)
            t = [int(r[h]) for h in hops]
            assert t[0] > 0, r
            for a, b, x, y in zip(hops, hops[1:], t, t[1:]):
                assert x <= y, f"{key}: {a} {x} after {b} {y}"
        want = sum(CLIENTS) * COMMANDS
        assert len(seen) == want, f"{len(seen)} commands traced, the rig sent {want}"
        per_inst = {}
        for inst, seq in seen:
            per_inst.setdefault(inst, set()).add(seq)
        assert len(per_inst) == sum(CLIENTS), per_inst.keys()
        for inst, seqs in per_inst.items():
            assert seqs == set(range(1, COMMANDS + 1)), f"instance {inst}: seqs {sorted(seqs)}"
        for n in CLIENTS:
            line = f"per-hop breakdown, {n} client(s): {n * COMMANDS} commands traced, 0 not in the trace"
            assert line in out.stdout, f"missing: {line}"
    print("PASS")


if __name__ == "__main__":
    main()
