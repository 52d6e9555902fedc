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

from gwclient import Client, gateway_port
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from fs_domain import private_domain  # noqa: E402

FIELDSIMD = None
TRACK = None  # fieldsim-forwarder-track (a DDS controller), optional
SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
W = 1.5  # s of sim time over which motion is measured
# The session grace period: a held row shows the route's reason this long
# (then session_expired); the directory's pushes are latest-wins, so a
# watcher that a loaded machine leaves seconds behind still sees it.
GRACE_S = 10.0
# The gateway's pings: far apart, so a test client starved of CPU on a
# loaded machine (its pongs seconds late) is neither hung up nor, when its
# route comes, taken for a peer that stopped answering; only the ping
# route's own server (PingTimeoutRoute) pings often.
PING_S, HANGUP_S = 10, 60
TREE_MASS = 250.0  # kg, the override every forwarder here is created with
LOCKSTEP_TIMEOUT_S = 2.0  # s: the lock-step route's controller silence
SETTLE_S = 4.5  # s of sim time: past the forwarder's hold settling time, 4 / (2 pi 0.15 Hz)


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
            "reset", 2, lambda last: {"axis": [0.6, 0.4, 0.0]},
            lambda last: {"axis": [0.0, 0.0, 0.0]}, [3e-3, 3e-3, 3e-3]),
    Machine("forwarder-setpoint", "forwarder", {"control": "setpoint", "tree_mass": TREE_MASS},
            # The explicit stop of set-point mode is built from the state the
            # operator saw (one publication and a network trip old), so it
            # trails the moving arm; the hold takes the pose at the step
            # boundary itself. 4 mrad (0.23 deg) covers that difference.
            "reset", 2, _sp_step, _sp_here, [5e-3, 5e-3, 5e-3]),
    Machine("forwarder-hydraulic", "forwarder", {"control": "hydraulic", "tree_mass": TREE_MASS},
            "reset", 2, lambda last: {"axis": [0.5, 0.4, 0.0]},
            lambda last: {"axis": [0.0, 0.0, 0.0]}, [3e-3, 3e-3, 3e-3]),
    Machine("shovel", "shovel", {}, "trip", 4, lambda last: {"mode": 0, "axis": [0.4, 0.3, 0.0]},
            lambda last: {"mode": 0, "axis": [0.0, 0.0, 0.0]}, [3e-3, 3e-3, 3e-3]),
]


# Cases the default run (ctest gateway_safety, in `make test`) leaves out,
# each with why; they stay in the matrix and run as their own test methods
# when FS_SAFETY_FULL=1 (`make test-safety`), and the default run lists them
# as skipped with the reason.
LEFT_OUT = {
    ("lockstep_timeout", "shovel"):
        "flaky: now and then the shovel twins go apart in lock-step although "
        "stepped alike and commanded alike at the same step (check_twins "
        "reports it: seen differing from step 3 on, the hoist by 2e-10 rad), "
        "and then reach a loaded dipper thousands of steps apart; the model "
        "is bit-for-bit deterministic offline under the same commands "
        "(60000 autopilot steps with observe and hold calls interleaved), so "
        "something the engine or gateway gives one twin in its first steps "
        "differs. A likely cause, since fixed in this file: commands were "
        "posted while a stepping request was still being stepped (the step "
        "reply comes once the steps are queued), so the twins took them at "
        "different steps (Case.stepped); with that it passed 2 of 2 runs at "
        "load 30, too few to put it back. Seen in the full matrix, the three forwarder "
        "lock-step cases on the same worker at once; run alone it passed 3 "
        "of 3 runs, and two lock-step shovels commanded and stepped alike "
        "next to three running forwarders stayed equal over 20 stepping "
        "requests of 100 steps",
}
FULL = os.environ.get("FS_SAFETY_FULL") == "1"


def default_machines(route):
    """MACHINES minus the ones LEFT_OUT of this route's default run."""
    return [m for m in MACHINES if FULL or (route, m.name) not in LEFT_OUT]


def left_out_machine(t, route, name):
    """The machine of one LEFT_OUT case, or skip (visibly, with why)."""
    if not FULL:
        t.skipTest("left out of the default run (FS_SAFETY_FULL=1 / make test-safety runs it): " +
                   LEFT_OUT[(route, name)])
    return [next(m for m in MACHINES if m.name == name)]


def start_fieldsimd(extra=(), gateway=None, env=None):
    cfg = {"gateway": {"port": 0, "session_grace_s": GRACE_S, "ping_s": PING_S, "hangup_s": HANGUP_S}}
    cfg["gateway"].update(gateway or {})
    fd, path = tempfile.mkstemp(suffix=".json", prefix="fs-safety-")
    with os.fdopen(fd, "w") as f:
        json.dump(cfg, f)
    proc = subprocess.Popen([FIELDSIMD, "--config", path, "--no-boot", "--workers", "1"] + list(extra),
                            stdin=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    lines = []
    port = gateway_port(proc, 30, lines)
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


async def wait_row(obs, inst, pred, timeout):
    """(row, None): a directory row of inst matching pred, from the updates
    pushed to obs (a watcher) since the call or a fresh list; (None, the
    last row seen) at the timeout. The pushed directory is latest-wins (docs/
    protocol.md, "watch"), so a row that lasts a moment can be missed; the
    rows waited for here last a grace period at least."""
    deadline = time.monotonic() + timeout
    seen = len(obs.directories)  # only updates from now on count
    while True:
        for d in obs.directories[seen:]:
            for r in d.get("instances", []):
                if r.get("id") == inst and pred(r):
                    return r, None
        listed = await obs.ok("list_instances")
        row = next((r for r in listed["instances"] if r["id"] == inst), None)
        if row and pred(row):
            return row, None
        if time.monotonic() > deadline:
            return None, row
        await asyncio.sleep(0.1)


def abort_connection(client):
    """The TCP connection ends with a reset, no close frame."""
    sock = client.ws.transport.get_extra_info("socket")
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    client.ws.transport.abort()


class Operator:
    """Sends commands with increasing seq over a websockets Client."""

    def __init__(self, inst, client):
        self.inst, self.c, self.seq = inst, client, 0

    async def send(self, fields, events=None, posted=False):
        """posted: with an id, and return once the gateway replies, which it
        does once the command is in the instance's mailbox (so a step
        request sent after it on another connection applies it)."""
        self.seq += 1
        m = {"op": "command", "instance": self.inst, "seq": self.seq, "fields": fields}
        if events:
            m["events"] = events
        if posted:
            del m["op"]
            await self.c.ok("command", **m)
        else:
            await self.c.ws.send(json.dumps(m))
        return self.seq


class Case:
    """One machine x events x route, on two identical instances driven the
    same way: `ref` gets the explicit zero command (its coast-down is the
    bound), `dut` gets the route at the same moment. One observer watches
    both; each instance has its own operator, whose own states echo its seq."""

    def __init__(self, t, host, machine, events, lockstep=False):
        self.t, self.host, self.m, self.events, self.lockstep = t, host, machine, events, lockstep
        self.clients = []
        self.extra_tol = 0.0
        self.delayed = False
        self.stepping = True
        self.step_n = 100  # steps per lock-step request
        self.requested = {}  # lock-step: instance -> steps requested so far

    def fail(self, msg):
        closed = ["%s %r" % (c.ws.close_code, c.ws.close_reason) for c in self.clients if c.ws.closed]
        raise AssertionError("%s events=%s: %s%s" % (self.m.name, self.events, msg,
                                                     (" (closed: %s)" % ", ".join(closed)) if closed else ""))

    async def client(self):
        c = await Client.connect(self.host)
        self.clients.append(c)
        return c

    async def open(self):
        # 25 publications per second of sim time, seen by the observer and
        # by the instance's operator.
        opts = {"rtf": self.m.rtf, "publish_hz": 25 * self.m.rtf}
        if self.lockstep:
            # Far longer than the test's own gaps between stepping requests
            # (a test starved of CPU at load 30 took over 4 s from a create
            # to its first step); the route's short timeout is set once the
            # last step is requested (run_lockstep).
            opts.update({"lockstep": True, "lockstep_timeout_s": 600.0})
        else:
            opts["paused"] = True  # both start together below: twins in step
        self.admin = await self.client()
        self.obs = await self.client()
        await self.obs.ok("watch", on=True)  # every directory change is kept
        fields = ["q", "setpoint", "tree_mass"] if self.m.model == "forwarder" else ["q", "payload", "phase"]
        self.ops = {}
        for role in ("ref", "dut"):
            r = await self.admin.ok("create", model=self.m.model, params=self.m.params, options=opts)
            inst = r["instance"]
            self.requested[inst] = 0  # created at step 0, and lock-step waits for a request
            setattr(self, role, inst)
            await self.obs.ok("subscribe", instance=inst, rate=25 * self.m.rtf, fields=fields)
            c = await self.client()
            await c.ok("take_control", instance=inst)
            await c.ok("subscribe", instance=inst, rate=25 * self.m.rtf, fields=["q"])
            self.ops[inst] = Operator(inst, client=c)
        self.inst = self.dut
        self.op_client = self.ops[self.dut].c
        if not self.lockstep:
            for inst in (self.ref, self.dut):
                await self.admin.ok("resume", instance=inst)

    async def close(self):
        for c in self.clients:
            try:
                c.ws.transport.resume_reading()
            except Exception:
                pass
            try:
                await c.close()
            except Exception:
                pass

    def states(self, inst=None):
        """The observer's states of inst (dut by default), in order: the
        client's own list, kept per instance as they arrive (filtering all
        of them on every look cost the loaded test more CPU than the
        server's stepping)."""
        return self.obs.states_of.setdefault(inst or self.dut, [])

    def last(self, inst=None):
        ss = self.states(inst)
        return ss[-1] if ss else None

    async def wait_row(self, pred, what, timeout=30.0):
        row, last = await wait_row(self.obs, self.dut, pred, timeout)
        if row is None:
            self.fail("timed out waiting for %s (row %r)" % (what, last))
        return row

    async def tick(self):
        """Let time pass: in lock-step (while the controller steps) step
        both instances alike; otherwise just wait."""
        if self.lockstep and self.stepping:
            # The previous request first: the test's waits tick every 20 ms
            # however far the worker is behind, and on a loaded machine the
            # requests queued up faster than they were stepped (21 600 steps
            # asked for, 700 still to go a minute later).
            await self.stepped()
            for inst in (self.ref, self.dut):
                await self.admin.ok("step", instance=inst, n=self.step_n)
                self.requested[inst] += self.step_n
            await asyncio.sleep(0.02)  # well inside the gateway's rate limit
        else:
            await asyncio.sleep(0.02)

    async def stepped(self, timeout=60.0):
        """Lock-step: wait, without stepping, until both twins have stepped
        every step requested so far (the end of each stepping request is
        published). The reply to `step` comes once the steps are queued, not
        done: a command posted while a batch still runs is taken at whatever
        step the worker is at in that twin's batch, so on a loaded machine
        (a worker slow through its batches of 100 or 1000 steps) the twins
        took the same command at different steps and went apart — by 0.2 rad
        of swing before the hold (load 40), and the shovel's in its first
        steps. Commanded only between finished batches, both take every
        command at the first step of the next."""
        # Asked of the directory over the admin connection (no states queue
        # ahead of its replies): a starved observer's view of the batch ends
        # lagged by more than the lock-step timeout.
        deadline = time.monotonic() + timeout
        while True:
            rows = {r["id"]: r for r in (await self.admin.ok("list_instances"))["instances"]}
            behind = {i: rows[i]["step"] for i in (self.ref, self.dut) if rows[i]["step"] < self.requested[i]}
            if not behind:
                return
            if time.monotonic() > deadline:
                self.fail("timed out waiting for the stepping requests to be done (%r of %r)" %
                          (behind, self.requested))
            await asyncio.sleep(0.01)

    async def wait_state(self, pred, what, inst=None, timeout=60.0):
        deadline = time.monotonic() + timeout
        ss, looked = self.states(inst), 0  # states before `looked` did not match
        while True:
            s = next((s for s in reversed(ss[looked:]) if pred(s)), None)
            if s:
                return s
            looked = len(ss)
            if time.monotonic() > deadline:
                self.fail("timed out waiting for " + what)
            await self.tick()

    async def first_at(self, t, what, inst=None):
        """The EARLIEST state of inst at or after sim time t (waiting for one)."""
        await self.wait_state(lambda s: s["t"] >= t, what, inst)
        return next(s for s in self.states(inst) if s["t"] >= t)

    async def run_for(self, sim_s):
        """Let sim time advance by sim_s on both instances."""
        for inst in (self.ref, self.dut):
            t0 = (await self.wait_state(lambda s: True, "a first state", inst))["t"]
            await self.wait_state(lambda s: s["t"] >= t0 + sim_s, "%.1f s of sim time" % sim_s, inst)

    async def applied(self, inst, seq, what):
        """The observer's first state of inst at or after the last publication
        BEFORE the operator's command `seq` took effect (the operator's own
        states echo its seq): a window from here holds all motion under it."""
        c = self.ops[inst].c
        deadline = time.monotonic() + 60
        while True:
            mine = next((s for s in c.states if s["instance"] == inst and s["seq"] >= seq), None)
            if mine:
                break
            if time.monotonic() > deadline:
                self.fail("timed out waiting for %s applied (seq %d)" % (what, seq))
            await self.tick()
        before = [s["t"] for s in c.states
                  if s["instance"] == inst and s["seq"] < seq and s["t"] <= mine["t"]]
        t0 = before[-1] if before else mine["t"]
        return await self.first_at(t0, what + " seen by the observer", inst)

    async def both(self, fields_of, events=None, what="a command"):
        """Send the same command to both (fields_of: state -> fields) and wait
        until each applies it."""
        for inst in (self.ref, self.dut):
            await self.wait_state(lambda s: True, "a first state", inst)
        # In lock-step, each command is in its mailbox after the last
        # stepping request is done (stepped) and before the next: a command
        # racing the step requests (they come over another connection) was
        # applied a request later in one twin than in the other now and
        # then, and the twins went apart.
        if self.lockstep:
            await self.stepped()
        sent = {inst: await self.ops[inst].send(fields_of(self.last(inst)), events, self.lockstep)
                for inst in (self.ref, self.dut)}
        out = {inst: await self.applied(inst, seq, what) for inst, seq in sent.items()}
        return out

    async def prepare(self):
        if self.events:
            await self.both(lambda last: {}, [self.m.event], "the event")
        if self.m.model == "shovel":
            # Dig until both dippers are loaded and out of the face, then
            # switch both to manual with one command each at the same moment:
            # in lock-step the twins then stay identical step for step (they
            # are stepped alike), running they differ by a network trip. (One
            # switched as soon as it was loaded and the other after waiting
            # for that: in lock-step the second dug on for another stepping
            # request of 1000 steps, and the twins were then a second of
            # autopilot apart, moving differently when the route came.)
            await self.both(lambda last: {"mode": 3}, None, "the autopilot")
            self.step_n = 1000
            for inst in (self.ref, self.dut):
                await self.wait_state(lambda s: s["fields"]["phase"] == 2 and s["fields"]["payload"] > 0,
                                      "a loaded dipper", inst, timeout=240)
            await self.both(self.m.zero, None, "manual mode")
            self.payload = {i: self.last(i)["fields"]["payload"] for i in (self.ref, self.dut)}
            self.step_n = 100
        self.t_checked = {}
        for i in (self.ref, self.dut):
            self.t_checked[i] = (await self.wait_state(lambda s: True, "a first state", i))["t"]
        await self.run_for(1.0)

    def check_twins(self, upto):
        """Stepped alike and commanded alike at the same step (lock-step),
        the twins are the same machine at every step up to `upto` that the
        observer has a state of both at (the end of each stepping request is
        published; others on the wall clock). Checked after the case, from
        the states kept: a wait for the observer in mid-case lets the
        lock-step timeout run out on a loaded machine."""
        by_step = {s["step"]: s for s in self.states(self.ref) if s["step"] <= upto}
        common = [s for s in self.states(self.dut) if s["step"] in by_step]
        if not common:
            self.fail("the lock-step twins have no states at the same step up to %d" % upto)
        first = next((s for s in common if s["fields"] != by_step[s["step"]]["fields"]), None)
        if first is not None:
            equal = [s["step"] for s in common if s["step"] < first["step"]]
            self.fail("the twins differ from step %d on (equal at %s): %r / %r" %
                      (first["step"], equal[-1] if equal else None,
                       by_step[first["step"]]["fields"], first["fields"]))

    async def drive(self, then_zero):
        """Both move the same way; for a route the gateway notices only after
        a timeout, both are stopped first."""
        await self.both(self.m.deflect, None, "the deflection")
        await self.run_for(0.6)
        if then_zero:
            # Stopped long before the route: longer than the slowest joint
            # loop's settling time (4.2 s: docs/protocol.md, "Holding still in
            # set-point mode"), so a set-point forwarder is at rest under its
            # stop when the route comes, whatever the machine's load does to
            # how much sim time the gateway's wall-clock timeouts leave.
            await self.both(self.m.zero, None, "the zero command")
            await self.run_for(SETTLE_S)

    async def reference(self):
        """The explicit zero command on ref: its coast-down over W."""
        self.ref_seq = await self.ops[self.ref].send(self.m.zero(self.last(self.ref)))

    async def measure_ref(self, start):
        if self.delayed:
            # Both were stopped long before the route took effect, or (lock-
            # step) both stopped stepping at the same step: ref's motion over
            # the same stretch of sim time (the twins run in step) is the
            # bound.
            s0 = await self.first_at(start, "ref at the hold's sim time", self.ref)
        else:
            s0 = await self.applied(self.ref, self.ref_seq, "the zero command")
        self.ref_s0 = s0
        await self.wait_state(lambda s: s["t"] >= s0["t"] + W, "W after the zero command", self.ref)

    async def held(self, reason, previous=None, timeout=30.0):
        """The directory names dut held for `reason`; returns held_since."""
        row = await self.wait_row(
            lambda r: r.get("hold_reason") == reason and r.get("held_since") is not None and
            (previous is None or r["held_since"] > previous),
            "hold_reason %s in the directory" % reason, timeout)
        return row["held_since"]

    async def check_after(self, held_since):
        start = held_since
        if self.delayed:
            # Both windows start at the same sim time. An observer that falls
            # behind (a test starved of CPU on a loaded machine) gets only
            # the latest state of each subscription (docs/protocol.md, "Flow
            # control"), so its first state of one twin at or after the hold
            # can come a good part of a second of sim time after the other's;
            # ref's window then started on an arm that had coasted that much
            # longer. From the later of the two, both measure the same
            # stretch.
            firsts = [await self.first_at(held_since, "a state after the hold", i)
                      for i in (self.ref, self.dut)]
            start = max(f["t"] for f in firsts)
        await self.measure_ref(start)
        h0 = await self.first_at(start, "a state after the hold")
        await self.wait_state(lambda s: s["t"] >= h0["t"] + W, "W after the hold")
        # ref's window runs to its first state at or past W, dut's to its
        # last within W. The observer's states of a twin can have a gap of a
        # second where it fell behind (latest-wins, as above), and a
        # coast-down is still going at the end of W: ref's bound measured to
        # its last state before such a gap was 0.064 rad against dut's 0.106
        # measured to the end (load ~30). So ref's bound covers at least W
        # whatever the gaps; dut's motion at most W.
        s0 = self.ref_s0
        rs = self.states(self.ref)
        r_end = next(s["t"] for s in rs if s["t"] >= s0["t"] + W)
        self.coast = maxdev([s for s in rs if s0["t"] <= s["t"] <= r_end], s0, 3)
        span = r_end - s0["t"]
        move = maxdev([s for s in self.states() if h0["t"] <= s["t"] <= h0["t"] + W], h0, 3)
        if os.environ.get("FS_SAFETY_DUMP"):
            with open(os.environ["FS_SAFETY_DUMP"], "a") as f:
                r0 = self.ref_s0
                f.write("%s events=%s ref from t=%.3f dut from t=%.3f (held_since %.3f) "
                        "span %.3f coast %s move %s\n" %
                        (self.m.name, self.events, r0["t"], h0["t"], held_since, span,
                         [round(c, 4) for c in self.coast], [round(c, 4) for c in move]))
                for k, (a, b) in enumerate(zip([x for x in self.states(self.ref) if x["t"] >= r0["t"] - 0.2],
                                               [x for x in self.states() if x["t"] >= h0["t"] - 0.2])):
                    if k < 40:
                        f.write("  %.3f %s   %.3f %s\n" % (a["t"], [round(v, 4) for v in a["fields"]["q"][:3]],
                                                         b["t"], [round(v, 4) for v in b["fields"]["q"][:3]]))
        for j in range(3):
            # The twins cannot be stopped at exactly the same step over a
            # (loaded) machine's network path, so their coast-downs start
            # from slightly different motion: twice the twin's plus tol. The
            # failures this is for move 0.1-0.3 rad (a reset, a set-point
            # sent back to the default pose, a stick still deflected).
            bound = 2.0 * self.coast[j] + self.m.tol[j] + self.extra_tol
            if move[j] > bound:
                self.fail("joint %d moved %.4g after the hold; the same machine's coast-down "
                          "under an explicit zero command was %.4g" % (j, move[j], self.coast[j]))
        self.check_invariants()

    def check_invariants(self):
        for inst in (self.ref, self.dut):
            ss = [s for s in self.states(inst) if s["t"] >= self.t_checked[inst]]
            for a, b in zip(ss, ss[1:]):
                if b["step"] < a["step"] or b["t"] < a["t"]:
                    self.fail("the step counter went back: %d -> %d" % (a["step"], b["step"]))
            for s in ss:
                f = s["fields"]
                if self.m.model == "forwarder" and abs(f["tree_mass"] - TREE_MASS) > 1e-9:
                    self.fail("tree_mass is %r, the instance was created with %r" % (f["tree_mass"], TREE_MASS))
                if self.m.model == "shovel" and (f["phase"] == 3 or
                                                 abs(f["payload"] - self.payload[inst]) > 1e-6):
                    self.fail("the dipper tripped (phase %r, payload %r of %r)" %
                              (f["phase"], f["payload"], self.payload[inst]))


# The WebSocket routes: name -> (reason in the directory, the machine is
# still moving at the route (instant routes) or was stopped just before (the
# ones the gateway notices only after a timeout), the route itself).
async def route_close(case):
    await case.op_client.ws.close()
    return await case.held("connection_closed")


async def route_abort(case):
    abort_connection(case.op_client)
    return await case.held("connection_lost")


async def route_ping(case):
    # The operator stops reading its socket: the gateway's pings go
    # unanswered (a peer that is gone without a word).
    # Nothing is sent to it any more, so the gateway's own send queue does
    # not close it first: only the unanswered pings do.
    await case.op_client.ok("unsubscribe", instance=case.dut)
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


class Quiet(unittest.IsolatedAsyncioTestCase):
    """asyncio's debug mode (on in IsolatedAsyncioTestCase) slows every
    callback down and floods the log; these tests do not need it."""

    async def asyncSetUp(self):
        asyncio.get_running_loop().set_debug(False)


class RouteServer(Quiet):
    """One fieldsimd (its gateway configured by GATEWAY) for the route
    cases of the test methods of a subclass."""
    GATEWAY = {}

    @classmethod
    def setUpClass(cls):
        cls.host = start_fieldsimd(["--no-dds"], gateway=cls.GATEWAY)

    @classmethod
    def tearDownClass(cls):
        assert stop_fieldsimd(cls.host) == 0, "fieldsimd exited with an error"

    async def run_route(self, name, machines=None):
        fn, stop_first = ROUTES[name]
        machines = machines or default_machines(name)

        async def one(machine, events):
            case = Case(self, self.host, machine, events)
            case.extra = None
            try:
                await case.open()
                await case.prepare()
                case.delayed = stop_first
                await case.drive(stop_first)
                await case.reference()
                held_since = await fn(case)
                await case.check_after(held_since)
            finally:
                if case.extra:
                    await case.extra.close()
                await case.close()

        # Half the cases at a time: the observers must keep up with every
        # state (a client that cannot is hung up on by the gateway).
        for events in (False, True):
            await asyncio.gather(*(one(m, events) for m in machines))


class WebSocketRoutes(RouteServer):
    async def test_ws_close(self):
        await self.run_route("ws_close")

    async def test_tcp_abort(self):
        await self.run_route("tcp_abort")

    async def test_session_grace_expiry(self):
        await self.run_route("session_grace_expiry")

    async def test_resume_on_another_connection(self):
        await self.run_route("resume_on_another_connection")

    async def test_lease_forced_by_admin(self):
        await self.run_route("lease_forced_by_admin")

    async def test_lease_released(self):
        await self.run_route("lease_released")

    async def test_lockstep_timeout(self):
        await self.run_lockstep(default_machines("lockstep_timeout"))

    async def test_lockstep_timeout_shovel(self):
        await self.run_lockstep(left_out_machine(self, "lockstep_timeout", "shovel"))

    async def run_lockstep(self, machines):
        async def one(machine, events):
            case = Case(self, self.host, machine, events, lockstep=True)
            try:
                await case.open()
                await case.prepare()
                await case.drive(False)
                # ref's explicit zero, posted (the reply to a command with an
                # id comes once it is in the instance's mailbox), then one
                # last step of both: ref applies its zero there, dut keeps
                # its deflection. Then both controllers stop stepping and
                # stay connected: both time out at that step and fall back
                # to running, ref under its zero (its hold is the same), dut
                # under the hold that replaced its deflection. The twins are
                # one machine up to that step, so both are measured from the
                # same sim time, held_since. (ref's coast-down measured from
                # its operator's echo instead started wherever that
                # subscription's wall-clock schedule had put a state after
                # the fallback: up to 40 ms of coast-down later than dut's
                # window, and the swing of the hydraulic crane moved 11 mrad
                # in those, which failed the case now and then.)
                await case.stepped()
                twins_upto = case.requested[case.ref]  # one machine up to here
                case.ref_seq = await case.ops[case.ref].send(case.m.zero(case.last(case.ref)),
                                                             posted=True)
                case.step_n = 1
                await case.tick()
                case.stepping = False
                for inst in (case.ref, case.dut):
                    # Counted from the end of that last step (the batch end);
                    # set after it, so it may run out at once: both are held
                    # at the same step either way.
                    await case.admin.ok("lockstep", instance=inst, on=True, timeout=LOCKSTEP_TIMEOUT_S)
                case.delayed = True  # ref from held_since, as dut
                held_since = await case.held("lockstep_timeout")
                await case.check_after(held_since)
                case.check_twins(twins_upto)
            finally:
                await case.close()

        for events in (False, True):
            await asyncio.gather(*(one(m, events) for m in machines))

    async def test_holds_logged_once_and_counted(self):
        """Each route is logged once with the instance and the reason, and
        /metrics counts the holds by reason."""
        case = Case(self, self.host, MACHINES[0], False)
        try:
            await case.open()
            await case.op_client.ok("release_control", instance=case.inst)
            await case.held("lease_released")
            await asyncio.sleep(0.5)
            pat = re.compile(r"instance %s \(forwarder\) held: lease_released" % re.escape(str(case.inst)))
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


class PingTimeoutRoute(RouteServer):
    """The ping route on a server of its own that pings every 2 s and hangs
    up 10 s after the last pong: the route comes within a test's patience,
    and a loaded machine has to leave the other clients without a pong for
    8 s before they are hung up too."""
    GATEWAY = {"ping_s": 2, "hangup_s": 10}

    async def test_ping_timeout(self):
        await self.run_route("ping_timeout")


class ResetBeforeHangup(Quiet):
    """A connection that ends without a close frame took one of two routes
    (docs/protocol.md, "When the controller goes away"): the gateway pings
    ping_s after the peer's last pong and hangs up hangup_s after it; that
    hang-up is ping_timeout (test_ping_timeout), and a reset before it is
    connection_lost, whether a ping is unanswered at that moment or not. A
    loaded operator's pong can be on its way for a second or more when its
    cable is cut: test_tcp_abort's operators were held for ping_timeout that
    way now and then. Here the operator stops reading before the reset, so a
    ping is surely unanswered then; the hang-up is far off."""
    PING_S, HANGUP_S = 1, 30

    @classmethod
    def setUpClass(cls):
        cls.host = start_fieldsimd(["--no-dds"], gateway={
            "ping_s": cls.PING_S, "hangup_s": cls.HANGUP_S, "session_grace_s": 120})

    @classmethod
    def tearDownClass(cls):
        assert stop_fieldsimd(cls.host) == 0, "fieldsimd exited with an error"

    async def test_reset_with_a_ping_unanswered_is_connection_lost(self):
        clients = []
        try:
            for _ in range(2):
                clients.append(await Client.connect(self.host))
            obs, op = clients
            await obs.ok("watch", on=True)
            inst = (await obs.ok("create", model="forwarder", params={"control": "joystick"}))["instance"]
            await op.ok("take_control", instance=inst)
            op.ws.transport.pause_reading()
            # Past the first unanswered ping (PING_S after the last pong),
            # HANGUP_S - 3 s before the hang-up.
            await asyncio.sleep(self.PING_S + 2.0)
            abort_connection(op)
            row, last = await wait_row(obs, inst, lambda r: r.get("hold_reason") is not None, 60)
            self.assertIsNotNone(row, "no hold in the directory (row %r)" % (last,))
            self.assertEqual(row["hold_reason"], "connection_lost", row)
        finally:
            for c in clients:
                try:
                    await c.close()
                except Exception:
                    pass


class LeaseHandover(Quiet):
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
            i, a = case.dut, case.ops[case.dut]
            a_in, b_in = 0.6, 0.05
            # Rates over the second half of each second (the set-point's own
            # ramp-up is over by then).
            await case.applied(i, await a.send({"axis": [a_in, 0, 0]}), "A's slew")
            await case.run_for(0.5)
            s = case.last()
            await case.run_for(0.5)
            e = case.last()
            rate_a = (e["fields"]["setpoint"][0] - s["fields"]["setpoint"][0]) / (e["t"] - s["t"])
            self.assertGreater(rate_a, 0)
            await case.applied(i, await a.send({"axis": [0, 0, 0]}), "A's stop")
            await case.run_for(1.0)
            await a.c.ok("release_control", instance=i)
            await case.held("lease_released")
            sp_a = case.last()["fields"]["setpoint"]
            q_a = case.last()["fields"]["q"]
            # B: a new operator, a small stick input.
            b = await case.client()
            await b.ok("take_control", instance=i)
            await b.ok("subscribe", instance=i, rate=25 * m.rtf, fields=["q"])
            ob = Operator(i, client=b)
            case.ops[i] = ob
            first_state = await case.applied(i, await ob.send({"axis": [b_in, 0, 0]}), "B's input")
            await case.run_for(0.5)
            s = case.last()
            await case.run_for(0.5)
            e = case.last()
            rate_b = (e["fields"]["setpoint"][0] - s["fields"]["setpoint"][0]) / (e["t"] - s["t"])
            self.assertAlmostEqual(rate_b / rate_a, b_in / a_in, delta=0.03 * b_in / a_in)
            # B's first command started where A left: the set-point did not
            # jump (it was A's when B's command took over, one publication at
            # most of B's rate later), boom and stick set where A left them,
            # the pose near A's, tree_mass and the reset counter untouched.
            first = first_state["fields"]["setpoint"]
            self.assertLess(abs(first[0] - sp_a[0]), rate_b * 0.1 + 1e-9)
            self.assertAlmostEqual(first[1], sp_a[1], delta=1e-9)
            self.assertAlmostEqual(first[2], sp_a[2], delta=1e-9)
            self.assertLess(abs(e["fields"]["q"][1] - q_a[1]), 5e-3)
            case.check_invariants()
        finally:
            await case.close()


class DdsControllerKilled(Quiet):
    """A DDS controller (fieldsim-forwarder-track) killed with SIGKILL while
    it drives the crane: the server holds it (controller_lost) and it moves
    no more than its own coast-down measured in the same test."""

    @classmethod
    def setUpClass(cls):
        if not TRACK:
            raise unittest.SkipTest("fieldsim-forwarder-track not built (no DDS)")
        cls.env = dict(os.environ)
        cls.env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(os.path.join(SRC, "config", "cyclonedds.xml"))
        cls.domain = str(private_domain())
        cls.host = start_fieldsimd(["--domain", cls.domain], env=cls.env)

    @classmethod
    def tearDownClass(cls):
        assert stop_fieldsimd(cls.host) == 0, "fieldsimd exited with an error"

    async def test_sigkill(self):
        """ref gets the explicit zero command while dut's controller is killed."""
        m = MACHINES[1]  # set-point mode: what the tracking controller drives
        case = Case(self, self.host, m, False)
        ctls = []
        try:
            await case.open()
            await case.prepare()
            # Hand both to a DDS controller each, the same trajectory.
            for inst in (case.ref, case.dut):
                await case.ops[inst].c.ok("release_control", instance=inst)
            await case.held("lease_released")
            q0 = {i: case.last(i)["fields"]["q"][0] for i in (case.ref, case.dut)}
            rows = (await case.obs.ok("list_instances"))["instances"]
            server = {r["id"]: r["server"] for r in rows}
            for inst in (case.ref, case.dut):
                # The DDS instance id: the server's id in the high 32 bits.
                gid = (int(server[inst]) << 32) | int(inst)
                ctls.append(subprocess.Popen(
                    [TRACK, "--domain", self.domain, "--instance", str(gid), "--tf", "30",
                     "--delta", "0.6,0.1,0"], env=self.env, stdin=subprocess.DEVNULL,
                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
            await case.wait_row(lambda r: r.get("leased") and r.get("hold_reason") is None,
                                "the DDS controller's lease and first command", timeout=60)
            for inst in (case.ref, case.dut):
                await case.wait_state(lambda s: abs(s["fields"]["q"][0] - q0[inst]) > 0.05,
                                      "the DDS controller moving the swing", inst, timeout=60)
            # ref: its controller stops it ("stop here", set-point on the pose)
            # over the WebSocket after an admin takeover; dut: SIGKILL.
            ctls[0].send_signal(signal.SIGTERM)
            ctls[1].send_signal(signal.SIGKILL)
            await case.admin.ok("take_control", instance=case.ref, force=True)
            case.ops[case.ref] = Operator(case.ref, client=case.admin)
            await case.admin.ok("subscribe", instance=case.ref, rate=25 * m.rtf, fields=["q"])
            await case.reference()
            # Two controllers cannot be started (nor the kill seen) at the same
            # step, so the twins are at slightly different points of the
            # trajectory: 20 mrad more (a hold that sent the arm back to its
            # default pose or finished the move would go 0.3-0.6 rad).
            case.extra_tol = 0.02
            held_since = await case.held("controller_lost", None, timeout=90)
            await case.check_after(held_since)
        finally:
            for c in ctls:
                if c.poll() is None:
                    c.kill()
                c.wait()
            await case.close()


# The parts ctest runs side by side (gateway_safety_<part>), each with its
# own servers and its own timeout: the whole file took ~165 s quietly and
# over ctest's 900 s on a machine at load 25-30. Every test is in exactly one
# part (parts_of checks it on every run with --part).
PARTS = {
    "close": ["WebSocketRoutes.test_ws_close", "WebSocketRoutes.test_tcp_abort"],
    "session": ["WebSocketRoutes.test_session_grace_expiry",
                "WebSocketRoutes.test_resume_on_another_connection"],
    "lease": ["WebSocketRoutes.test_lease_forced_by_admin", "WebSocketRoutes.test_lease_released",
              "WebSocketRoutes.test_holds_logged_once_and_counted", "LeaseHandover"],
    "lockstep": ["WebSocketRoutes.test_lockstep_timeout", "WebSocketRoutes.test_lockstep_timeout_shovel"],
    "ping": ["PingTimeoutRoute", "ResetBeforeHangup"],
    "dds": ["DdsControllerKilled"],
}


def parts_of(module, registered):
    """The test ids of each part; raises if a test is in no part or in two,
    or if the parts registered (ctest's list) are not PARTS."""
    if registered is not None and sorted(registered) != sorted(PARTS):
        raise SystemExit("ctest registers the parts %s, the file has %s" % (sorted(registered), sorted(PARTS)))
    loader = unittest.TestLoader()

    def ids(suite):
        for t in suite:
            if isinstance(t, unittest.TestSuite):
                yield from ids(t)
            else:
                yield t.id()
    every = sorted(ids(loader.loadTestsFromModule(module)))
    of = {p: sorted(ids(loader.loadTestsFromNames(names, module))) for p, names in PARTS.items()}
    placed = sorted(i for v in of.values() for i in v)
    if placed != every:
        missing = sorted(set(every) - set(placed))
        twice = sorted({i for i in placed if placed.count(i) > 1})
        raise SystemExit("PARTS must hold every test once: missing %s, twice %s" % (missing, twice))
    return of


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--track")
    ap.add_argument("--part", choices=sorted(PARTS), help="run this part of the tests only")
    ap.add_argument("--all-parts", help="the parts ctest registers, comma-separated (checked)")
    args, rest = ap.parse_known_args()
    FIELDSIMD = args.fieldsimd
    TRACK = args.track
    if args.part:
        module = sys.modules[__name__]
        of = parts_of(module, args.all_parts.split(",") if args.all_parts else None)
        rest = [i.split(".", 1)[1] for i in of[args.part]] + rest
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
