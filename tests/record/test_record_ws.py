"""Recording in fieldsimd, end to end: the record op over the WebSocket
gateway (admin only), a session of joystick commands, pause, step, reset and
lease changes on both machines, then `fieldsim-model replay --check` must
reproduce every recorded state bit for bit; and the "record.all" option
records an instance from its creation to its destruction.

Runs a real fieldsimd (no DDS) on a free loopback port; Python's websockets
is the client. Usage: test_record_ws.py --fieldsimd BIN --model BIN
"""
import argparse
import asyncio
import csv
import io
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "gateway"))
from gwclient import Client, Fieldsimd  # noqa: E402
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from fs_domain import private_domain  # noqa: E402

ADMIN = "record-test-admin-token-0123456789abcdef"
OBSERVER = "record-test-observer-token-0123456789abcdef"


def start_server(cfg, workdir):
    """fieldsimd (no DDS) with this config, written into workdir."""
    return Fieldsimd(FIELDSIMD, cfg, workdir)


def config(workdir, record):
    return {
        "dds": {"enabled": False},
        "instances": [{"machine": "forwarder", "overrides": {"control": "joystick"}},
                      {"machine": "shovel"}],
        "gateway": {"port": 0, "tokens": [{"name": "admin", "token": ADMIN, "role": "admin"},
                                          {"name": "obs", "token": OBSERVER,
                                           "role": "observer"}]},
        "record": dict({"dir": workdir}, **record),
    }


def replay_check(path):
    out = subprocess.run([MODEL, "replay", path, "--check"], capture_output=True, text=True,
                         timeout=300)
    return out.returncode, out.stdout + out.stderr


class RecordOp(unittest.TestCase):
    def assert_error(self, r, code, what=""):
        """r is an error with this code. The whole answer goes into the
        failure: a reply where an error was expected has no "code", and a
        bare r["code"] said only KeyError: 'code' (seen once, not since)."""
        self.assertEqual((r.get("type"), r.get("code")), ("error", code), "%s %r" % (what, r))

    def test_record_op_session_replays_bit_identically(self):
        with tempfile.TemporaryDirectory() as tmp:
            srv = start_server(config(tmp, {"state_hz": 50}), tmp)
            try:
                asyncio.run(self.session(srv, tmp))
            finally:
                srv.stop()
            for name in ("ws-forwarder.mcap", "ws-shovel.mcap"):
                rc, text = replay_check(os.path.join(tmp, name))
                print(text, end="")
                self.assertEqual(rc, 0, text)
                self.assertIn("bit-identical", text)
                m = re.search(r"(\d+) states, (\d+) bit-identical", text)
                self.assertTrue(m and m.group(1) == m.group(2) and int(m.group(1)) > 10, text)
                self.assertRegex(text, r"[1-9]\d* commands, 1 resets")

    async def session(self, srv, tmp):
        obs = await Client.connect(srv, token=OBSERVER)
        adm = await Client.connect(srv, token=ADMIN)
        insts = (await adm.ok("list_instances"))["instances"]
        ids = {i["model"]: i["id"] for i in insts}
        self.assertEqual(set(ids), {"forwarder", "shovel"})
        # Only admins record.
        r = await obs.req("record", instance=ids["shovel"], action="start")
        self.assert_error(r, "forbidden")
        # The network names a file, never a path.
        for bad in ("../evil.mcap", "/tmp/x.mcap", "x.txt", ".hidden.mcap"):
            r = await adm.req("record", instance=ids["shovel"], action="start", name=bad)
            self.assert_error(r, "bad_request", bad)
        r = await adm.req("record", instance=ids["shovel"], action="stop")
        self.assert_error(r, "not_found")
        for m in ("forwarder", "shovel"):
            r = await adm.ok("record", instance=ids[m], action="start", name="ws-%s.mcap" % m)
            self.assertEqual(r["path"], os.path.join(tmp, "ws-%s.mcap" % m))
        r = await adm.req("record", instance=ids["shovel"], action="start")
        self.assertEqual(r["type"], "error")  # already recorded

        seq = 0

        async def joystick(n, t0):
            nonlocal seq
            for k in range(n):
                t = t0 + 0.05 * k
                for m in ("forwarder", "shovel"):
                    seq += 1
                    await adm.ok("command", instance=ids[m], seq=seq,
                                 fields={"axis": [0.5 * math.sin(t + j) for j in range(3)]})
                await asyncio.sleep(0.01)

        for m in ids:
            await adm.ok("take_control", instance=ids[m])
        await joystick(20, 0.0)
        for m in ids:
            await adm.ok("pause", instance=ids[m])
            await adm.ok("step", instance=ids[m], n=20)
        await asyncio.sleep(0.2)
        await joystick(3, 1.0)  # commands while paused apply at the next step
        for m in ids:
            await adm.ok("step", instance=ids[m], n=5)
            await adm.ok("release_control", instance=ids[m])  # a lease change
            await adm.ok("take_control", instance=ids[m])
            await adm.ok("resume", instance=ids[m])
            await adm.ok("set_rtf", instance=ids[m], rtf=2.0)
        await joystick(15, 2.0)
        for m in ids:
            await adm.ok("reset", instance=ids[m])
        await joystick(15, 3.0)
        for m in ("forwarder", "shovel"):
            r = await adm.ok("record", instance=ids[m], action="stop")
            self.assertEqual(r["error"], "")
            self.assertEqual(r["dropped"], 0)
            self.assertGreater(r["messages"], 20)
        await self.live_replay(srv, obs, adm, ids)
        await obs.close()
        await adm.close()

    async def live_replay(self, srv, obs, adm, ids):
        """Replay a finished recording into a live instance: observable like
        any other, seekable forward (a mid-run recording: not backward)."""
        r = await obs.req("replay", name="ws-forwarder.mcap")
        self.assert_error(r, "forbidden")
        r = await adm.req("replay", name="missing.mcap")
        self.assert_error(r, "bad_request")
        r = await adm.req("replay", name="../ws-forwarder.mcap")
        self.assert_error(r, "bad_request")
        r = await adm.ok("replay", name="ws-forwarder.mcap", rtf=0.02)
        live = r["instance"]
        insts = {i["id"]: i for i in (await adm.ok("list_instances"))["instances"]}
        self.assertEqual(insts[live]["model"], "forwarder")
        await obs.ok("subscribe", instance=live, rate=50)
        await obs.wait_state(lambda m: m.get("instance") == live, what="a replayed state")
        r = await adm.req("replay_seek", instance=live, step=10 ** 9)
        self.assert_error(r, "bad_request")
        r = await adm.req("replay_seek", instance=ids["shovel"], step=1)
        self.assert_error(r, "not_found")
        # At 0.02x, 300 steps take 15 s; the seek gets there at once.
        await adm.ok("replay_seek", instance=live, step=300)
        await obs.wait_state(lambda m: m.get("instance") == live and m.get("step", 0) >= 300,
                             timeout=5, what="the state after the seek")
        r = await adm.req("replay_seek", instance=live, step=10)
        self.assert_error(r, "bad_request")  # began mid-run: forward only
        # Nobody else commands a replay: it holds the lease.
        r = await adm.req("command", instance=live, seq=1, fields={"axis": [0.1, 0, 0]})
        self.assertEqual(r["type"], "error")
        await adm.ok("destroy", instance=live)

    def test_record_all_from_creation_to_destruction(self):
        with tempfile.TemporaryDirectory() as tmp:
            cfg = config(tmp, {"all": True, "state_hz": 0})
            cfg["instances"] = []
            srv = start_server(cfg, tmp)
            try:
                asyncio.run(self.create_destroy(srv))
                deadline = time.monotonic() + 10
                files = []
                while time.monotonic() < deadline and not files:
                    files = [f for f in os.listdir(tmp) if f.endswith(".mcap")]
                    time.sleep(0.1)
            finally:
                srv.stop()
            self.assertEqual(len(files), 1, files)
            self.assertTrue(files[0].startswith("fieldsim-shovel-"), files[0])
            rc, text = replay_check(os.path.join(tmp, files[0]))
            print(text, end="")
            self.assertEqual(rc, 0, text)
            # every step recorded: states = steps + 1 (the first), from step 0
            m = re.search(r"(\d+) steps .*? (\d+) states, (\d+) bit-identical", text)
            self.assertTrue(m, text)
            self.assertEqual(m.group(2), m.group(3))

    def test_fieldsim_ctl_records_and_replays(self):
        with tempfile.TemporaryDirectory() as tmp:
            srv = start_server(config(tmp, {"state_hz": 50}), tmp)
            gw = ["--gateway", "127.0.0.1:%d" % srv.port]
            try:
                def ctl(*args, token=ADMIN):
                    out = subprocess.run([CTL] + list(args) + gw + ["--token", token],
                                         capture_output=True, text=True, timeout=60)
                    return out.returncode, out.stdout + out.stderr
                rc, text = ctl("record", "start", "1", "--name", "ctl.mcap", token=OBSERVER)
                self.assertEqual(rc, 1, text)  # refused: observers do not record
                self.assertIn("forbidden", text)
                rc, text = ctl("record", "start", "1", "--name", "ctl.mcap")
                self.assertEqual(rc, 0, text)
                self.assertEqual(json.loads(text)["path"], os.path.join(tmp, "ctl.mcap"))
                time.sleep(1.0)
                rc, text = ctl("record", "stop", "1")
                self.assertEqual(rc, 0, text)
                self.assertGreater(json.loads(text)["messages"], 5)
                rc, text = ctl("replay", "ctl.mcap", "--rtf", "0.1")
                self.assertEqual(rc, 0, text)
                live = json.loads(text)["instance"]
                rc, text = ctl("replay-seek", live, "600")  # ahead of a 0.1x replay
                self.assertEqual(rc, 0, text)
                rc, text = ctl("record", "stop", "2")
                self.assertEqual(rc, 1, text)  # not being recorded
            finally:
                srv.stop()
            rc, text = replay_check(os.path.join(tmp, "ctl.mcap"))
            self.assertEqual(rc, 0, text)

    def test_ctl_watch_jsonl_and_csv(self):
        """fieldsim-ctl watch --format jsonl|csv over DDS (a private domain):
        strict JSON (no NaN), every field; CSV with units in the header."""
        with tempfile.TemporaryDirectory() as tmp:
            # A private domain as tests/dds/dds_test.h claims it, and a server
            # id of our own all the same.
            dom = str(private_domain())
            server_id = str(0x5EC0000 + os.getpid() % 65536)
            env = dict(os.environ)
            env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(
                os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config",
                             "cyclonedds.xml"))
            srv = subprocess.Popen([FIELDSIMD, "--domain", dom, "--server-id", server_id,
                                    "--no-gateway", "--workers", "1"], cwd=tmp,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
            try:
                def ctl(*args):
                    out = subprocess.run([CTL, "--domain", dom, "--timeout", "5"] + list(args),
                                         capture_output=True, text=True, timeout=60, env=env)
                    self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
                    return out.stdout
                inst = None
                deadline = time.monotonic() + 20
                while inst is None and time.monotonic() < deadline:
                    for line in ctl("list").splitlines()[1:]:
                        cols = line.split()
                        if len(cols) > 2 and cols[1] == server_id and cols[2] == "forwarder":
                            inst = cols[0]
                    time.sleep(0.2)
                self.assertIsNotNone(inst)

                def strict(text):
                    return json.loads(text, parse_constant=lambda c: self.fail("%s in JSON" % c))
                rows = [strict(l) for l in ctl("watch", inst, "--count", "5", "--format",
                                               "jsonl").splitlines()]
                self.assertEqual(len(rows), 5)
                for r in rows:
                    self.assertIn("step", r)
                    self.assertIn("q", r)
                    self.assertEqual(len(r["q"]), 5)
                lines = list(csv.reader(io.StringIO(
                    ctl("watch", inst, "--count", "5", "--format", "csv"))))
                self.assertEqual(len(lines), 6)
                head = lines[0]
                self.assertEqual(head[:2], ["step", "sim_time [s]"])
                self.assertIn("q[1] [rad]", head)
                self.assertIn("base[0] [m, rad]", head)
                for cells in lines[1:]:
                    self.assertEqual(len(cells), len(head))
                    int(cells[0])
                    float(cells[1])
            finally:
                srv.terminate()
                srv.wait(20)

    def test_record_op_refused_when_disabled(self):
        with tempfile.TemporaryDirectory() as tmp:
            srv = start_server(config(tmp, {"enabled": False}), tmp)
            try:
                asyncio.run(self.refused(srv))
            finally:
                srv.stop()
            self.assertEqual([f for f in os.listdir(tmp) if f.endswith(".mcap")], [])

    async def refused(self, srv):
        adm = await Client.connect(srv, token=ADMIN)
        iid = (await adm.ok("list_instances"))["instances"][0]["id"]
        r = await adm.req("record", instance=iid, action="start")
        self.assert_error(r, "unsupported")
        await adm.close()

    async def create_destroy(self, srv):
        adm = await Client.connect(srv, token=ADMIN)
        r = await adm.ok("create", model="shovel")
        iid = r["instance"]
        await asyncio.sleep(0.3)
        await adm.ok("destroy", instance=iid)
        await adm.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--ctl", required=True)
    args, rest = ap.parse_known_args()
    FIELDSIMD, MODEL, CTL = args.fieldsimd, args.model, args.ctl
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
