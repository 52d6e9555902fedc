"""Live exercises on a real fieldsimd, end to end over the WebSocket gateway:
exercise_start (admin only) hands the lease to the trainee's station, a
scripted operator drives the machine from that station, the run ends at the
goal, at the time limit or at an admin's exercise_stop with an exercise_end
event, and the live score (the run's result, written beside its recording)
equals the offline score of the recording (`fieldsim-model score FILE.mcap
--exercise FILE.json`), value for value.

Runs fieldsimd (no DDS) on a free loopback port; Python's websockets is the
client (tests/gateway/gwclient.py).
Usage: test_live_exercise.py --fieldsimd BIN --model BIN --ctl BIN --exercises DIR
"""
import argparse
import asyncio
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "gateway"))
from gwclient import Client, Fieldsimd  # noqa: E402

ADMIN = "live-test-admin-token-0123456789abcdef"
TRAINEE = "live-test-trainee-token-0123456789abcdef"
OTHER = "live-test-other-operator-token-0123456789"
OBSERVER = "live-test-observer-token-0123456789abcdef"


def start_server(workdir):
    """fieldsimd (no DDS) with the tokens above, recording into workdir."""
    cfg = {
        "dds": {"enabled": False},
        "gateway": {"port": 0, "tokens": [
            {"name": "instructor", "token": ADMIN, "role": "admin"},
            {"name": "seat", "token": TRAINEE, "role": "operator"},
            {"name": "other", "token": OTHER, "role": "operator"},
            {"name": "obs", "token": OBSERVER, "role": "observer"}]},
        "record": {"dir": workdir},
    }
    return Fieldsimd(FIELDSIMD, cfg, workdir)


def load_exercise(name):
    with open(os.path.join(EXERCISES, name + ".json")) as f:
        return json.load(f)


def offline_score(recording, exercise_file):
    out = subprocess.run([MODEL, "score", recording, "--exercise", exercise_file],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


async def station(srv, token, name):
    c = await Client.connect(srv, token=token)
    if name is not None:
        await c.ws.close()
        c.reader.cancel()
        c = await Client.connect(srv, hello=False)
        r = await c.req("hello", token=token, station=name)
        assert r["type"] == "reply", r
        c.hello = r
    return c


def events(c, kind, instance):
    return [e for e in c.events if e.get("event") == kind and e.get("instance") == instance]


async def drive_setpoint(c, instance, targets, until, careless=False):
    """The scripted operator at the station: a proportional law on the
    forwarder's joystick set-point (1.5 /s, at most a third of the stick),
    or, careless, full deflection back and forth. Commands every 20 ms."""
    seq = 0
    t0 = time.monotonic()
    while not until():
        st = c.states[-1]["fields"] if c.states else None
        if st is not None:
            axis = [0.0] * 3
            for j, v in targets:
                err = v - st["setpoint"][j]
                if careless:
                    axis[j] = 1.0 if int((time.monotonic() - t0) / 0.7) % 2 == 0 else -1.0
                else:
                    axis[j] = max(-0.35, min(0.35, 1.5 * err))
            seq += 1
            await c.ws.send(json.dumps({"op": "command", "instance": instance, "seq": seq,
                                        "fields": {"axis": axis}}))
        await asyncio.sleep(0.02)
        if time.monotonic() - t0 > 90:
            raise AssertionError("the run did not end within 90 s")
    return seq


class LiveExercise(unittest.TestCase):
    def assert_live_equals_offline(self, end, tmp):
        """The run's result (written beside the recording at full precision)
        against fieldsim-model score of the recording; the event's copy of it
        (sent with 10 significant digits) against both."""
        rec = end["recording"]
        self.assertTrue(rec.startswith(tmp) and os.path.exists(rec), rec)
        with open(rec + ".result.json") as f:
            live = json.load(f)
        off = offline_score(rec, rec + ".exercise.json")
        for k in ("score", "goal", "goal_t", "duration_s"):
            self.assertEqual(live[k], off[k], k)
        self.assertEqual([m["value"] for m in live["metrics"]],
                         [m["value"] for m in off["metrics"]])
        self.assertEqual([(r["fired"], r["total"]) for r in live["rules"]],
                         [(r["fired"], r["total"]) for r in off["rules"]])
        self.assertEqual([(e["t"], e["rule"], e["score"]) for e in live["events"]],
                         [(e["t"], e["rule"], e["score"]) for e in off["events"]])
        print("%s: live %r offline %r over %r s, %d rules fired" % (
            end["reason"], live["score"], off["score"], off["duration_s"], len(off["events"])))
        self.assertAlmostEqual(end["score"], off["score"], places=6)
        self.assertAlmostEqual(end["result"]["duration_s"], off["duration_s"], places=6)
        return live, off

    def test_live_exercises(self):
        with tempfile.TemporaryDirectory() as tmp:
            srv = start_server(tmp)
            try:
                asyncio.run(self.session(srv, tmp))
            finally:
                self.assertEqual(srv.stop(), 0)

    async def session(self, srv, tmp):
        adm = await Client.connect(srv, token=ADMIN)
        obs = await Client.connect(srv, token=OBSERVER)
        other = await Client.connect(srv, token=OTHER)
        trainee = await station(srv, TRAINEE, "bay-1")
        self.assertEqual(trainee.hello["station"], "bay-1")
        self.assertEqual(adm.hello["station"], "instructor")  # the token's name by default

        # Only admins start, stop and list exercises.
        for c in (obs, other, trainee):
            for op, args in (("exercise_start", {"exercise": "forwarder-setpoint"}),
                             ("exercise_list", {}), ("exercise_stop", {"instance": "1"})):
                r = await c.req(op, **args)
                self.assertEqual((r["type"], r["code"]), ("error", "forbidden"), (op, r))
        # What the network may name, and malformed exercises.
        r = await adm.req("exercise_start", exercise="../config/fieldsimd")
        self.assertEqual(r["code"], "bad_request", r)
        r = await adm.req("exercise_start", exercise="no-such-exercise")
        self.assertEqual(r["code"], "not_found", r)
        bad = load_exercise("forwarder-setpoint")
        bad["scoring"]["rules"][1]["when"] = "sometimes"
        r = await adm.req("exercise_start", exercise=bad)
        self.assertEqual(r["code"], "bad_request", r)
        self.assertIn("scoring.rules[1].when", r["message"])
        r = await adm.req("exercise_start", exercise="forwarder-setpoint", station="bay-9")
        self.assertEqual(r["code"], "not_found", r)
        self.assertEqual((await adm.ok("exercise_list"))["exercises"], [])

        # 1. The goal: the set-point exercise by name, for station bay-1.
        r = await adm.ok("exercise_start", exercise="forwarder-setpoint", station="bay-1")
        inst = r["instance"]
        self.assertEqual((r["machine"], r["station"]), ("forwarder", "bay-1"))
        await trainee.wait_for(lambda: events(trainee, "exercise_started", inst), 5,
                               "exercise_started at the station")
        # The lease is the station's: the trainee commands without take_control;
        # another operator cannot take it.
        r = await other.req("take_control", instance=inst)
        self.assertEqual(r["code"], "lease_held", r)
        r = await trainee.ok("command", instance=inst, seq=1, fields={"axis": [0, 0, 0]})
        await trainee.ok("subscribe", instance=inst, rate_hz=50, fields=["setpoint", "q"])
        rows = (await adm.ok("exercise_list"))["exercises"]
        self.assertEqual(len(rows), 1)
        row = rows[0]
        self.assertEqual((row["instance"], row["station"], row["machine"], row["state"],
                          row["exercise"]), (inst, "bay-1", "forwarder", "running",
                                             "forwarder-setpoint"))
        ex = load_exercise("forwarder-setpoint")
        targets = [(int(re.match(r"q\[(\d)\]", g["field"]).group(1)), g["value"])
                   for g in ex["task"]["targets"]]
        await drive_setpoint(trainee, inst, targets,
                             lambda: events(trainee, "exercise_end", inst))
        end = events(trainee, "exercise_end", inst)[0]
        self.assertEqual(end["reason"], "goal", end)
        self.assertTrue(end["goal"])
        # The instructor saw the same end, and the live score on the way.
        await adm.wait_for(lambda: events(adm, "exercise_end", inst), 5, "end at the admin")
        self.assertTrue(events(trainee, "exercise_score", inst), "no live score at the station")
        self.assertFalse(events(obs, "exercise_end", inst), "an observer got another's events")
        live, off = self.assert_live_equals_offline(end, tmp)
        self.assertTrue(off["goal"])
        # Each rule that fired reached the station as an event, with its score.
        rules = events(trainee, "exercise_rule", inst)
        self.assertEqual([e["rule"] for e in rules], [e["rule"] for e in live["events"]])
        # The lease ended with the run: the machine holds, commands are refused.
        r = await trainee.req("command", instance=inst, seq=10 ** 6, fields={"axis": [1, 0, 0]})
        self.assertEqual(r["type"], "error", r)
        row = (await adm.ok("exercise_list"))["exercises"][0]
        self.assertEqual((row["state"], row["reason"]), ("ended", "goal"))

        # 2. The time limit: an exercise sent inline, a careless trainee.
        short = load_exercise("forwarder-setpoint")
        short["time_limit_s"] = 3
        r = await adm.ok("exercise_start", exercise=short, station="bay-1")
        inst2 = r["instance"]
        await trainee.ok("subscribe", instance=inst2, rate_hz=50, fields=["setpoint", "q"])
        await drive_setpoint(trainee, inst2, targets,
                             lambda: events(trainee, "exercise_end", inst2), careless=True)
        end = events(trainee, "exercise_end", inst2)[0]
        self.assertEqual(end["reason"], "time_limit", end)
        live, off = self.assert_live_equals_offline(end, tmp)
        self.assertFalse(off["goal"])
        self.assertAlmostEqual(off["duration_s"], 3.0, places=9)

        # 3. An admin's stop, through fieldsim-ctl (exercise start FILE --station).
        path = os.path.join(tmp, "zones.json")
        with open(path, "w") as f:
            json.dump(load_exercise("forwarder-setpoint"), f)
        out = subprocess.run([CTL, "exercise", "start", path, "--station", "bay-1",
                              "--gateway", "127.0.0.1:%d" % srv.port, "--token", ADMIN],
                             capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 0, out.stderr)
        inst3 = json.loads(out.stdout)["instance"]
        await trainee.ok("subscribe", instance=inst3, rate_hz=50, fields=["setpoint", "q"])
        stop_at = time.monotonic() + 1.5
        await drive_setpoint(trainee, inst3, targets, lambda: time.monotonic() > stop_at)
        out = subprocess.run([CTL, "exercise", "stop", inst3, "--gateway",
                              "127.0.0.1:%d" % srv.port, "--token", ADMIN],
                             capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 0, out.stderr)
        result = json.loads(out.stdout)["result"]
        self.assertEqual(result["reason"], "stopped")
        await trainee.wait_for(lambda: events(trainee, "exercise_end", inst3), 5, "stop's end")
        end = events(trainee, "exercise_end", inst3)[0]
        self.assertEqual(end["reason"], "stopped")
        live, off = self.assert_live_equals_offline(end, tmp)
        self.assertGreater(off["duration_s"], 0.2)  # 1.5 s of wall time, less on a loaded host
        r = await adm.req("exercise_stop", instance=inst3)
        self.assertEqual(r["code"], "not_found", r)
        out = subprocess.run([CTL, "exercise", "list", "--gateway", "127.0.0.1:%d" % srv.port,
                              "--token", OBSERVER], capture_output=True, text=True, timeout=30)
        self.assertEqual(out.returncode, 1, out.stdout)
        for c in (adm, obs, other, trainee):
            await c.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--ctl", required=True)
    ap.add_argument("--exercises", required=True)
    args, rest = ap.parse_known_args()
    FIELDSIMD, MODEL, CTL, EXERCISES = args.fieldsimd, args.model, args.ctl, args.exercises
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
