"""The instructor's ops on a real fieldsimd over the WebSocket gateway:
fault (inject / clear a fault the model represents), freeze / unfreeze a
trainee's instance, report (the HTML report of a recorded exercise run).

- list_models names each machine's faults;
- a fault reaches the trainee's station and the admins as an event, is
  recorded (the recording's event channel names it) and named in the
  report; malformed and out-of-range faults are refused, non-admins are
  refused;
- a frozen instance holds still (its step does not advance), nobody can
  resume, step or lock-step it, the station sees "frozen" / "unfrozen";
- the recording of a run with a fault replays bit for bit
  (fieldsim-model replay --check).

Usage: test_instructor_ops.py --fieldsimd BIN --model BIN
"""
import argparse
import asyncio
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "gateway"))
import test_live_exercise as live  # noqa: E402
from gwclient import Client  # noqa: E402


def events(c, kind, instance):
    return [e for e in c.events if e.get("event") == kind and e.get("instance") == instance]


async def step_of(adm, inst):
    rows = (await adm.ok("list_instances"))["instances"]
    return next(r for r in rows if r["id"] == inst)["step"]


class InstructorOps(unittest.TestCase):
    def test_instructor_ops(self):
        with tempfile.TemporaryDirectory() as tmp:
            srv = live.start_server(tmp)
            try:
                asyncio.run(self.session(srv, tmp))
            finally:
                self.assertEqual(srv.stop(), 0)

    async def session(self, srv, tmp):
        adm = await Client.connect(srv, token=live.ADMIN)
        other = await Client.connect(srv, token=live.OTHER)
        trainee = await live.station(srv, live.TRAINEE, "bay-1")

        models = {m["name"]: m for m in (await adm.ok("list_models"))["models"]}
        fw = {f["name"]: f for f in models["forwarder"]["faults"]}
        self.assertEqual(sorted(fw), ["line_pressure_loss", "stuck_spool", "supply_pressure"])
        self.assertEqual(fw["stuck_spool"]["targets"], ["swing", "boom", "stick"])
        self.assertEqual([f["name"] for f in models["shovel"]["faults"]], ["current_limit"])

        r = await adm.ok("exercise_start", exercise="forwarder-setpoint", station="bay-1")
        inst = r["instance"]
        await trainee.wait_for(lambda: events(trainee, "exercise_started", inst), 5, "started")
        await trainee.ok("subscribe", instance=inst, rate_hz=20)
        await trainee.ok("command", instance=inst, seq=1, fields={"axis": [0, 0.3, 0]})

        # Refused: a non-admin, unknown names, a value out of range, no value.
        for c in (trainee, other):
            for op in ("fault", "freeze", "unfreeze", "report"):
                args = {"instance": inst, "fault": "stuck_spool", "target": "boom",
                        "name": "x.mcap"}
                r = await c.req(op, **args)
                self.assertEqual((r["type"], r["code"]), ("error", "forbidden"), (op, r))
        for args, code in (({"fault": "leak", "target": "boom"}, "bad_request"),
                           ({"fault": "stuck_spool", "target": "tail"}, "bad_request"),
                           ({"fault": "supply_pressure", "target": "pump", "value": 1.5},
                            "bad_request"),
                           ({"fault": "supply_pressure", "target": "pump", "value": "x"},
                            "bad_request"),
                           ({"fault": "supply_pressure", "target": "pump"}, "bad_request"),
                           ({"fault": "stuck_spool", "target": "boom", "action": "break"},
                            "bad_request"),
                           ({"fault": "stuck_spool"}, "bad_request")):
            r = await adm.req("fault", instance=inst, **args)
            self.assertEqual((r["type"], r.get("code")), ("error", code), (args, r))
        r = await adm.req("fault", instance="999", fault="stuck_spool", target="boom")
        self.assertEqual(r["code"], "not_found", r)

        # Inject: the station and the admin hear of it.
        r = await adm.ok("fault", instance=inst, fault="supply_pressure", target="pump",
                         value=0.5)
        self.assertEqual((r["action"], r["value"]), ("inject", 0.5))
        r = await adm.ok("fault", instance=inst, fault="stuck_spool", target="boom")
        await trainee.wait_for(lambda: len(events(trainee, "fault", inst)) == 2, 5, "faults")
        ev = events(trainee, "fault", inst)
        self.assertEqual([(e["fault"], e["target"], e["action"]) for e in ev],
                         [("supply_pressure", "pump", "inject"), ("stuck_spool", "boom", "inject")])
        self.assertEqual(ev[0]["by"], "instructor")
        await adm.wait_for(lambda: len(events(adm, "fault", inst)) == 2, 5, "admin events")
        await asyncio.sleep(0.3)
        await adm.ok("fault", instance=inst, fault="stuck_spool", target="boom", action="clear")

        # Freeze: the machine holds still and nobody moves its time on.
        await adm.ok("freeze", instance=inst)
        await trainee.wait_for(lambda: events(trainee, "frozen", inst), 5, "frozen event")
        s0 = await step_of(adm, inst)
        await asyncio.sleep(0.4)
        self.assertEqual(await step_of(adm, inst), s0)
        r = await trainee.req("step", instance=inst, n=5)
        self.assertEqual(r["code"], "bad_request", r)
        self.assertIn("frozen", r["message"])
        for op, args in (("resume", {}), ("step", {"n": 1}), ("lockstep", {"on": True})):
            r = await adm.req(op, instance=inst, **args)
            self.assertEqual(r["code"], "bad_request", (op, r))
        self.assertEqual(await step_of(adm, inst), s0)
        await adm.ok("unfreeze", instance=inst)
        await trainee.wait_for(lambda: events(trainee, "unfrozen", inst), 5, "unfrozen event")
        await asyncio.sleep(0.3)
        self.assertGreater(await step_of(adm, inst), s0)

        # The run ends; its recording names the faults and replays bit for bit.
        r = await adm.ok("exercise_stop", instance=inst, _timeout=30)
        rec = r["result"]["recording"] if "recording" in r["result"] else None
        rec = rec or next(e for e in (await adm.ok("exercise_list"))["exercises"]
                          if e["instance"] == inst)["recording"]
        out = subprocess.run([MODEL, "replay", rec, "--check"], capture_output=True, text=True,
                             timeout=300)
        self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
        off = live.offline_score(rec, rec + ".exercise.json")
        # The live result names the same faults at the same times (the
        # reply carries 10 significant digits).
        lf = r["result"]["faults"]
        self.assertEqual([(f["fault"], f["target"], f["action"], f["value"]) for f in lf],
                         [(f["fault"], f["target"], f["action"], f["value"]) for f in off["faults"]])
        for a, b in zip(lf, off["faults"]):
            self.assertAlmostEqual(a["t"], b["t"], places=9)
        self.assertEqual([(f["fault"], f["target"], f["action"]) for f in off["faults"]],
                         [("supply_pressure", "pump", "inject"), ("stuck_spool", "boom", "inject"),
                          ("stuck_spool", "boom", "clear")])
        r = await adm.ok("report", name=os.path.basename(rec), _timeout=60)
        self.assertIn("<h2>Faults</h2>", r["html"])
        self.assertIn("stuck_spool", r["html"])
        self.assertEqual(r["score"], off["score"])
        r = await adm.req("report", name="../x.mcap")
        self.assertEqual(r["code"], "bad_request", r)
        r = await adm.req("report", name="nothing-here.mcap")
        self.assertEqual(r["code"], "not_found", r)
        for c in (adm, other, trainee):
            await c.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--model", required=True)
    args, rest = ap.parse_known_args()
    live.FIELDSIMD = args.fieldsimd
    live.MODEL = MODEL = args.model
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
