#!/usr/bin/env python3
"""A machine holds still when its controller goes away (docs/protocol.md,
"When the controller goes away"), driven with Python's websockets (a client
that is not ours) against a real fieldsimd on a free loopback port.

The matrix: every WebSocket route of "the controller went away" x {forwarder
joystick, forwarder set-point, forwarder hydraulic, shovel} x {an event used
before or not}. The same for a lock-step controller that stops stepping.
Each case, in one instance:

  1. (events) the machine's event is used once (forwarder reset, shovel
     trip), so the model's last acted-on counter is 1;
  2. (shovel) the autopilot digs until the dipper is loaded, so a trip
     would be seen: payload gone, phase "dumping";
  3. the coast-down: the operator moves the machine, then sends an explicit
     zero command ("stop here"); the observer measures how far each actuated
     joint still moves from the state that applied it, over W seconds of sim
     time;
  4. the operator moves it the same way again and the route happens; the
     directory must name the instance held with the route's reason, and from
     the first state at or after held_since the joints must move no more than
     the coast-down of step 3 (the expectation comes from the machine
     itself, in the same test);
  5. the step counter and sim time never go back, tree_mass (a parameter
     override) is still in effect, and the shovel's dipper did not trip.

The lease handover test: operator A leaves the crane slewed, B takes
control and sends a small stick input; the set-point moves by exactly that
input (its rate is the one A's input showed, scaled by the input ratio),
and nothing else moves or fires.

No assertion is about how fast anything is; waits are bounded and measured
in the instance's sim time.
"""
import argparse
import asyncio
import json
import os
import re
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time
import unittest

from gwclient import Client

FIELDSIMD = None
TRACK = None  # fieldsim-forwarder-track (a DDS controller), optional
SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
W = 1.5  # s of sim time over which motion is measured
GRACE_S = 2.0
TREE_MASS = 250.0  # kg, the override every forwarder here is created with


def maxdev(states, s0, joints):
    """Largest |q_j(t) - q_j(t0)| over the states, per joint."""
    q0 = s0["fields"]["q"]
    return [max(abs(s["fields"]["q"][j] - q0[j]) for s in states) for j in range(joints)]


class Machine:
    def __init__(self, name, model, params, event, rtf, deflect, zero, tol):
        self.name, self.model, self.params, self.event = name, model, params, event
        self.rtf, self.deflect, self.zero, self.tol = rtf, deflect, zero, tol


def _sp_step(last):
    sp = last["fields"]["setpoint"]
    return {"setpoint": [sp[0] + 0.3, sp[1] + 0.08, sp[2]]}


def _sp_here(last):
    return {"setpoint": last["fields"]["q"][:3]}


MACHINES = [
    Machine("forwarder-joystick", "forwarder", {"control": "joystick", "tree_mass": TREE_MASS},
            "reset", 4, lambda last: {"axis": [0.6, 0.4, 0.0]},
            lambda last: {"axis": [0.0, 0.0, 0.0]}, [2e-3, 2e-3, 2e-3]),
    Machine("forwarder-setpoint", "forwarder", {"control": "setpoint", "tree_mass": TREE_MASS},
            "reset", 4, _sp_step, _sp_here, [2e-3, 2e-3, 2e-3]),
    Machine("forwarder-hydraulic", "forwarder", {"control": "hydraulic", "tree_mass": TREE_MASS},
            "reset", 4, lambda last: {"axis": [0.5, 0.4, 0.0]},
            lambda last: {"axis": [0.0, 0.0, 0.0]}, [2e-3, 2e-3, 2e-3]),
    Machine("shovel", "shovel", {}, "trip", 8, lambda last: {"mode": 0, "axis": [0.4, 0.3, 0.0]},
            lambda last: {"mode": 0, "axis": [0.0, 0.0, 0.0]}, [2e-3, 2e-3, 2e-3]),
]


def start_fieldsimd(extra=(), gateway=None, env=None):
    cfg = {"gateway": {"port": 0, "session_grace_s": GRACE_S, "ping_s": 1, "hangup_s": 3}}
    cfg["gateway"].update(gateway or {})
    fd, path = tempfile.mkstemp(suffix=".json", prefix="fs-safety-")
    with os.fdopen(fd, "w") as f:
        json.dump(cfg, f)
    log = tempfile.TemporaryFile()
    proc = subprocess.Popen([FIELDSIMD, "--config", path, "--no-boot", "--workers", "1"] + list(extra),
                            stdin=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    port = None
    deadline = time.monotonic() + 30
    lines = []
    while port is None and time.monotonic() < deadline:
        line = proc.stderr.readline().decode()
        if not line:
            break
        lines.append(line)
        m = re.search(r"gateway http://127\.0\.0\.1:(\d+)/", line)
        if m:
            port = int(m.group(1))
    os.unlink(path)
    if port is None:
        proc.kill()
        raise RuntimeError("fieldsimd did not start: %r" % lines)
    # Keep reading its log (the hold messages) so the pipe never fills.
    logged = list(lines)

    def pump():
        for raw in proc.stderr:
            logged.append(raw.decode(errors="replace"))
    import threading
    threading.Thread(target=pump, daemon=True).start()

    class H:
        scheme = "ws"
    h = H()
    h.url = "ws://127.0.0.1:%d/" % port
    h.port, h.proc, h.log = port, proc, logged
    return h


def stop_fieldsimd(h):
    if os.environ.get("FS_SAFETY_LOG"):
        sys.stderr.write("".join(h.log))
    if h.proc.poll() is not None:
        sys.stderr.write("fieldsimd exited early (%r); its log:\n%s" % (h.proc.returncode, "".join(h.log[-30:])))
    if h.proc.poll() is None:
        h.proc.send_signal(signal.SIGTERM)
        try:
            h.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            h.proc.kill()
            h.proc.wait()
    return h.proc.returncode


class Operator:
    """Sends commands with increasing seq over a websockets Client."""

    def __init__(self, inst, client):
        self.inst, self.c, self.seq = inst, client, 0

    async def send(self, fields, events=None):
        self.seq += 1
        m = {"op": "command", "instance": self.inst, "seq": self.seq, "fields": fields}
        if events:
            m["events"] = events
        await self.c.ws.send(json.dumps(m))
        return self.seq


class Case:
    """One machine x events x route: its instance, observer and operator."""

    def __init__(self, t, host, machine, events, lockstep=False):
        self.t, self.host, self.m, self.events, self.lockstep = t, host, machine, events, lockstep
        self.log = []

    def fail(self, msg):
        raise AssertionError("%s events=%s: %s" % (self.m.name, self.events, msg))

    async def open(self):
        opts = {"rtf": self.m.rtf, "publish_hz": 200}
        if self.lockstep:
            opts.update({"lockstep": True, "lockstep_timeout_s": 0.5})
        self.admin = await Client.connect(self.host)
        r = await self.admin.ok("create", model=self.m.model, params=self.m.params, options=opts)
        self.inst = r["instance"]
        self.obs = await Client.connect(self.host)
        fields = ["q", "setpoint", "tree_mass"] if self.m.model == "forwarder" else ["q", "payload", "phase"]
        await self.obs.ok("subscribe", instance=self.inst, rate=100, fields=fields)
        # The operator subscribes too: the states it gets echo its own seq.
        self.op_client = await Client.connect(self.host)
        await self.op_client.ok("take_control", instance=self.inst)
        await self.op_client.ok("subscribe", instance=self.inst, rate=50, fields=["q"])
        self.op = Operator(self.inst, client=self.op_client)

    async def close(self):
        for c in (self.op_client, self.obs, self.admin):
            try:
                c.ws.transport.resume_reading()
            except Exception:
                pass
            try:
                await c.close()
            except Exception:
                pass

    def states(self):
        return [s for s in self.obs.states if s["instance"] == self.inst]

    def last(self):
        ss = self.states()
        return ss[-1] if ss else None

    async def row(self):
        r = await self.obs.ok("list_instances")
        return next((i for i in r["instances"] if i["id"] == self.inst), None)

    async def wait_row(self, pred, what, timeout=20.0):
        deadline = time.monotonic() + timeout
        while True:
            row = await self.row()
            if row and pred(row):
                return row
            if time.monotonic() > deadline:
                self.fail("timed out waiting for %s (row %r)" % (what, row))
            await asyncio.sleep(0.05)

    async def wait_state(self, pred, what, timeout=30.0):
        deadline = time.monotonic() + timeout
        while True:
            s = next((s for s in reversed(self.states()) if pred(s)), None)
            if s:
                return s
            if time.monotonic() > deadline:
                self.fail("timed out waiting for " + what)
            if self.lockstep and self.stepping:
                await self.admin.ok("step", instance=self.inst, n=20)
            else:
                await asyncio.sleep(0.01)

    async def run_for(self, sim_s):
        """Let sim time advance by sim_s (stepping it in lock-step)."""
        t0 = (await self.wait_state(lambda s: True, "a first state"))["t"]
        await self.wait_state(lambda s: s["t"] >= t0 + sim_s, "%.1f s of sim time" % sim_s)

    async def applied(self, seq, what):
        """The observer's first state under the operator's command `seq` (the
        operator's own states echo its seq)."""
        deadline = time.monotonic() + 30
        while True:
            mine = next((s for s in self.op_client.states
                         if s["instance"] == self.inst and s["seq"] >= seq), None)
            if mine:
                break
            if time.monotonic() > deadline:
                self.fail("timed out waiting for %s applied (seq %d; the operator saw %r)" % (what, seq, [s["seq"] for s in self.op_client.states[-3:]] + self.op_client.others[-3:]))
            if self.lockstep and self.stepping:
                await self.admin.ok("step", instance=self.inst, n=20)
            else:
                await asyncio.sleep(0.01)
        return await self.wait_state(lambda s: s["t"] >= mine["t"], what + " seen by the observer")

    async def prepare(self):
        self.stepping = True
        if self.events:
            await self.applied(await self.op.send({}, [self.m.event]), "the event")
        if self.m.model == "shovel":
            # Dig until the dipper is loaded and out of the face.
            await self.op.send({"mode": 3})
            await self.wait_state(lambda s: s["fields"]["phase"] == 2 and s["fields"]["payload"] > 0,
                                  "a loaded dipper", timeout=60)
            await self.applied(await self.op.send(self.m.zero(self.last())), "manual mode")
        self.t_checked = self.last()["t"]  # states from here on must be monotonic
        await self.run_for(1.0)

    async def coast_down(self):
        await self.op.send(self.m.deflect(self.last()))
        await self.run_for(0.6)
        s0 = await self.applied(await self.op.send(self.m.zero(self.last())), "the zero command")
        await self.run_for(W)
        ss = [s for s in self.states() if s0["t"] <= s["t"] <= s0["t"] + W]
        self.coast = maxdev(ss, s0, 3)
        self.payload = s0["fields"].get("payload")

    async def move_again(self, then_zero):
        await self.op.send(self.m.deflect(self.last()))
        await self.run_for(0.6)
        if then_zero:
            await self.applied(await self.op.send(self.m.zero(self.last())), "the zero command")
            await self.run_for(0.3)

    async def held(self, reason, previous=None):
        """The directory names the instance held for `reason`; returns held_since."""
        row = await self.wait_row(
            lambda r: r.get("hold_reason") == reason and r.get("held_since") is not None and
            (previous is None or r["held_since"] > previous),
            "hold_reason %s in the directory" % reason)
        return row["held_since"]

    async def check_after(self, held_since):
        self.stepping = not self.lockstep  # after a lock-step timeout it runs by itself
        h0 = await self.wait_state(lambda s: s["t"] >= held_since, "a state after the hold")
        await self.wait_state(lambda s: s["t"] >= h0["t"] + W, "W after the hold")
        ss = [s for s in self.states() if h0["t"] <= s["t"] <= h0["t"] + W]
        move = maxdev(ss, h0, 3)
        for j in range(3):
            bound = max(1.5 * self.coast[j], self.coast[j] + self.m.tol[j])
            if move[j] > bound:
                self.fail("joint %d moved %.4g after the hold; its own coast-down was %.4g" %
                          (j, move[j], self.coast[j]))
        self.check_invariants()

    def check_invariants(self):
        ss = [s for s in self.states() if s["t"] >= self.t_checked]
        for a, b in zip(ss, ss[1:]):
            if b["step"] < a["step"] or b["t"] < a["t"]:
                self.fail("the step counter went back: %d -> %d" % (a["step"], b["step"]))
        for s in ss:
            f = s["fields"]
            if self.m.model == "forwarder" and abs(f["tree_mass"] - TREE_MASS) > 1e-9:
                self.fail("tree_mass is %r, the instance was created with %r" % (f["tree_mass"], TREE_MASS))
            if self.m.model == "shovel" and (f["phase"] == 3 or abs(f["payload"] - self.payload) > 1e-6):
                self.fail("the dipper tripped (phase %r, payload %r of %r)" % (f["phase"], f["payload"], self.payload))


# The WebSocket routes: name -> (reason in the directory, the machine is
# still moving at the route (instant routes) or was stopped just before (the
# ones the gateway notices only after a timeout), the route itself).
async def route_close(case):
    await case.op_client.ws.close()
    return await case.held("connection_closed")


async def route_abort(case):
    sock = case.op_client.ws.transport.get_extra_info("socket")
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    case.op_client.ws.transport.abort()  # RST, no close frame
    return await case.held("connection_lost")


async def route_ping(case):
    # The operator stops reading its socket: the gateway's pings go
    # unanswered (a peer that is gone without a word).
    case.op_client.ws.transport.pause_reading()
    return await case.held("ping_timeout")


async def route_grace(case):
    await case.op_client.ws.close()
    first = await case.held("connection_closed")
    return await case.held("session_expired", first)


async def route_resume(case):
    other = await Client.connect(case.host, session=case.op_client.session)
    assert other.hello.get("resumed"), other.hello
    case.extra = other
    return await case.held("session_resumed")


async def route_forced(case):
    await case.admin.ok("take_control", instance=case.inst, force=True)
    return await case.held("lease_forced")


async def route_released(case):
    await case.op_client.ok("release_control", instance=case.inst)
    return await case.held("lease_released")


ROUTES = {
    "ws_close": (route_close, False),
    "tcp_abort": (route_abort, False),
    "ping_timeout": (route_ping, True),
    "session_grace_expiry": (route_grace, True),
    "resume_on_another_connection": (route_resume, False),
    "lease_forced_by_admin": (route_forced, False),
    "lease_released": (route_released, False),
}


class WebSocketRoutes(unittest.IsolatedAsyncioTestCase):
    @classmethod
    def setUpClass(cls):
        cls.host = start_fieldsimd(["--no-dds"])

    @classmethod
    def tearDownClass(cls):
        assert stop_fieldsimd(cls.host) == 0, "fieldsimd exited with an error"

    async def run_route(self, name):
        fn, stop_first = ROUTES[name]

        async def one(machine, events):
            case = Case(self, self.host, machine, events)
            case.extra = None
            try:
                await case.open()
                await case.prepare()
                await case.coast_down()
                await case.move_again(stop_first)
                held_since = await fn(case)
                await case.check_after(held_since)
            finally:
                if case.extra:
                    await case.extra.close()
                await case.close()

        await asyncio.gather(*(one(m, e) for m in MACHINES for e in (False, True)))

    async def test_ws_close(self):
        await self.run_route("ws_close")

    async def test_tcp_abort(self):
        await self.run_route("tcp_abort")

    async def test_ping_timeout(self):
        await self.run_route("ping_timeout")

    async def test_session_grace_expiry(self):
        await self.run_route("session_grace_expiry")

    async def test_resume_on_another_connection(self):
        await self.run_route("resume_on_another_connection")

    async def test_lease_forced_by_admin(self):
        await self.run_route("lease_forced_by_admin")

    async def test_lease_released(self):
        await self.run_route("lease_released")

    async def test_lockstep_timeout(self):
        async def one(machine, events):
            case = Case(self, self.host, machine, events, lockstep=True)
            try:
                await case.open()
                await case.prepare()
                await case.coast_down()
                await case.move_again(False)
                case.stepping = False  # the controller stops stepping, and stays connected
                held_since = await case.held("lockstep_timeout")
                await case.check_after(held_since)
            finally:
                await case.close()

        await asyncio.gather(*(one(m, e) for m in MACHINES for e in (False, True)))

    async def test_holds_logged_once_and_counted(self):
        """Each route is logged once with the instance and the reason, and
        /metrics counts the holds by reason."""
        case = Case(self, self.host, MACHINES[0], False)
        try:
            await case.open()
            await case.op_client.ok("release_control", instance=case.inst)
            await case.held("lease_released")
            await asyncio.sleep(0.5)
            pat = re.compile(r"instance %s\b.*held.*lease_released" % re.escape(str(case.inst)))
            hits = [line for line in self.host.log if pat.search(line)]
            self.assertEqual(len(hits), 1, hits)
            import urllib.request
            with urllib.request.urlopen("http://127.0.0.1:%d/metrics" % self.host.port, timeout=5) as r:
                text = r.read().decode()
            m = re.search(r'^fieldsim_holds_total\{reason="lease_released"\} (\d+)', text, re.M)
            self.assertIsNotNone(m, text)
            self.assertGreaterEqual(int(m.group(1)), 1)
            self.assertRegex(text, r"(?m)^fieldsim_instances_held \d+")
        finally:
            await case.close()


class LeaseHandover(unittest.IsolatedAsyncioTestCase):
    """A leaves the crane slewed; B's first small input moves it by that
    input only (set-point rate scaled by the input ratio, other joints and
    tree_mass untouched, no reset fired)."""

    @classmethod
    def setUpClass(cls):
        cls.host = start_fieldsimd(["--no-dds"])

    @classmethod
    def tearDownClass(cls):
        assert stop_fieldsimd(cls.host) == 0, "fieldsimd exited with an error"

    async def test_handover(self):
        m = MACHINES[0]
        case = Case(self, self.host, m, True)
        try:
            await case.open()
            await case.prepare()  # A used the reset event once
            a_in, b_in = 0.6, 0.05
            s = await case.applied(await case.op.send({"axis": [a_in, 0, 0]}), "A's slew")
            await case.run_for(1.0)
            e = case.last()
            rate_a = (e["fields"]["setpoint"][0] - s["fields"]["setpoint"][0]) / (e["t"] - s["t"])
            self.assertGreater(rate_a, 0)
            a_end = await case.applied(await case.op.send({"axis": [0, 0, 0]}), "A's stop")
            await case.run_for(1.0)
            await case.op_client.ok("release_control", instance=case.inst)
            await case.held("lease_released")
            sp_a = case.last()["fields"]["setpoint"]
            q_a = case.last()["fields"]["q"]
            self.assertGreater(sp_a[0], a_end["fields"]["setpoint"][0] - 1e-9)
            # B: a new operator, a small stick input.
            b = await Client.connect(self.host)
            await b.ok("take_control", instance=case.inst)
            ob = Operator(case.inst, client=b)
            s = await case.applied(await ob.send({"axis": [b_in, 0, 0]}), "B's input")
            await case.run_for(1.0)
            e = case.last()
            rate_b = (e["fields"]["setpoint"][0] - s["fields"]["setpoint"][0]) / (e["t"] - s["t"])
            self.assertAlmostEqual(rate_b / rate_a, b_in / a_in, delta=0.02 * b_in / a_in)
            # B's first command started where A left: no jump of the
            # set-point (at most one step of B's input), boom and stick set
            # where A left them, the pose near A's.
            first = s["fields"]["setpoint"]
            self.assertLess(abs(first[0] - sp_a[0]), rate_b * 0.05 + 1e-9)
            self.assertAlmostEqual(first[1], sp_a[1], delta=1e-9)
            self.assertAlmostEqual(first[2], sp_a[2], delta=1e-9)
            self.assertLess(abs(e["fields"]["q"][1] - q_a[1]), 5e-3)
            case.check_invariants()
            await b.close()
        finally:
            await case.close()


class DdsControllerKilled(unittest.IsolatedAsyncioTestCase):
    """A DDS controller (fieldsim-forwarder-track) killed with SIGKILL while
    it drives the crane: the server holds it (controller_lost) and it moves
    no more than its own coast-down measured in the same test."""

    @classmethod
    def setUpClass(cls):
        if not TRACK:
            raise unittest.SkipTest("fieldsim-forwarder-track not built (no DDS)")
        cls.env = dict(os.environ)
        cls.env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(os.path.join(SRC, "config", "cyclonedds.xml"))
        cls.domain = str(150 + os.getpid() % 70)
        cls.host = start_fieldsimd(["--domain", cls.domain], env=cls.env)

    @classmethod
    def tearDownClass(cls):
        assert stop_fieldsimd(cls.host) == 0, "fieldsimd exited with an error"

    async def test_sigkill(self):
        m = MACHINES[1]  # set-point mode: what the tracking controller drives
        case = Case(self, self.host, m, False)
        try:
            await case.open()
            await case.prepare()
            await case.coast_down()
            await case.op_client.ok("release_control", instance=case.inst)
            await case.held("lease_released")
            ctl = subprocess.Popen([TRACK, "--domain", self.domain, "--instance", str(case.inst),
                                    "--tf", "30", "--delta", "0.6,0.1,0"],
                                   env=self.env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.DEVNULL)
            try:
                q0 = case.last()["fields"]["q"][0]
                await case.wait_state(lambda s: abs(s["fields"]["q"][0] - q0) > 0.02,
                                      "the DDS controller moving the swing", timeout=60)
            finally:
                ctl.send_signal(signal.SIGKILL)
                ctl.wait()
            held_since = await case.held("controller_lost", None)
            await case.check_after(held_since)
        finally:
            await case.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--track")
    args, rest = ap.parse_known_args()
    FIELDSIMD = args.fieldsimd
    TRACK = args.track
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
