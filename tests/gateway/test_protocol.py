#!/usr/bin/env python3
"""Protocol tests of the fieldsim.v1 gateway, driven by Python's websockets
(a client that is not ours) against tests/gateway/gw_test_host.

Expectations come from the protocol document and from the test machine's
physics (test_cart.c: a pushed cart moves the way it is pushed and its speed
stays below force/damping; a brake event zeroes its speed), not from
recorded output. No assertion is about how fast anything is.
"""
import argparse
import asyncio
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

import websockets

from gwclient import Client, Host, RawClient

HOST_BIN = None
WEB_ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "clients", "web")
CART_DAMPING = 5.0  # test_cart.c params_default


def cart_options(**kw):
    opt = {"publish_hz": 200}
    opt.update(kw)
    return opt


class LocalMode(unittest.IsolatedAsyncioTestCase):
    """No tokens, loopback: everyone is admin (the `make run` default)."""

    @classmethod
    def setUpClass(cls):
        cls.host = Host(HOST_BIN, {"web_root": WEB_ROOT, "session_grace_s": 3})

    @classmethod
    def tearDownClass(cls):
        assert cls.host.close() == 0, "test host exited with an error"

    async def asyncSetUp(self):
        self.c = await Client.connect(self.host)

    async def asyncTearDown(self):
        await self.c.close()

    async def create(self, **opt):
        r = await self.c.ok("create", model="testcart", options=cart_options(**opt))
        return r["instance"]

    async def test_hello_local_mode(self):
        h = self.c.hello
        self.assertEqual(h["type"], "reply")
        self.assertEqual(h["id"], 1)
        self.assertEqual(h["role"], "admin")
        self.assertTrue(h["local_mode"])
        self.assertEqual(h["protocol"], "fieldsim.v1")
        self.assertEqual(len(h["session"]), 32)
        r = await self.c.req("hello")
        self.assertEqual((r["type"], r["code"]), ("error", "bad_request"))

    async def test_request_before_hello(self):
        c = await Client.connect(self.host, hello=False)
        r = await c.req("list_instances")
        self.assertEqual(r["type"], "error")
        self.assertEqual(r["code"], "unauthenticated")
        self.assertEqual(r["op"], "list_instances")
        await c.close()

    async def test_ping_echoes(self):
        r = await self.c.ok("ping", t=12.5)
        self.assertEqual(r["t"], 12.5)

    async def test_string_id(self):
        fut = asyncio.get_event_loop().create_future()
        self.c.pending["req-7"] = fut
        await self.c.send_raw(json.dumps({"op": "ping", "id": "req-7"}))
        r = await asyncio.wait_for(fut, 5)
        self.assertEqual(r["type"], "reply")

    async def test_lists(self):
        models = (await self.c.ok("list_models"))["models"]
        cart = next(m for m in models if m["name"] == "testcart")
        self.assertEqual([f["name"] for f in cart["command_fields"]], ["force", "target", "brake"])
        self.assertEqual(cart["command_fields"][1]["count"], 2)
        servers = (await self.c.ok("list_servers"))["servers"]
        self.assertEqual(len(servers), 1)
        iid = await self.create()
        inst = (await self.c.ok("list_instances"))["instances"]
        mine = [i for i in inst if i["id"] == iid]
        self.assertEqual(len(mine), 1)
        self.assertEqual(mine[0]["model"], "testcart")
        await self.c.ok("destroy", instance=iid)

    async def test_create_destroy_directory(self):
        await self.c.ok("watch", on=True)
        await self.c.wait_for(lambda: self.c.directories, what="first directory")
        iid = await self.create()
        await self.c.wait_for(lambda: any(i["id"] == iid for i in self.c.directories[-1]["instances"]),
                              what="directory with the new instance")
        await self.c.ok("destroy", instance=iid)
        await self.c.wait_for(lambda: all(i["id"] != iid for i in self.c.directories[-1]["instances"]),
                              what="directory without it")
        r = await self.c.req("destroy", instance=iid)
        self.assertEqual(r["code"], "not_found")
        r = await self.c.req("create", model="no-such-machine")
        self.assertEqual(r["code"], "not_found")
        r = await self.c.req("create", model="testcart", params={"mass": -1})
        self.assertEqual(r["code"], "bad_request")
        r = await self.c.req("create", model="testcart", options={"dtt": 0.001})
        self.assertEqual(r["code"], "bad_request")

    async def test_params_change_the_physics(self):
        # Same push, twice the mass: half the acceleration, so after the same
        # number of lock-free steps from rest the heavy cart is slower.
        ids = [await self.create(paused=True),]
        r = await self.c.ok("create", model="testcart", params={"mass": 20},
                            options=cart_options(paused=True))
        ids.append(r["instance"])
        for iid in ids:
            await self.c.ok("take_control", instance=iid)
            await self.c.ok("subscribe", instance=iid, rate_hz=0)
            # Posted into the instance's mailbox before the reply (engine.h):
            # the first step below applies it.
            await self.c.ok("command", instance=iid, seq=1, fields={"force": 10.0})
        for iid in ids:
            await self.c.ok("step", instance=iid, n=100)
        v = []
        for iid in ids:
            s = await self.c.wait_state(lambda s, iid=iid: s["instance"] == iid and s["step"] == 100)
            self.assertEqual(s["seq"], 1)
            v.append(s["fields"]["v"])
        self.assertGreater(v[0], 0)
        self.assertAlmostEqual(v[0] / v[1], 2.0, delta=0.1)
        for iid in ids:
            await self.c.ok("destroy", instance=iid)

    async def test_time_control(self):
        iid = await self.create(paused=True)
        await self.c.ok("subscribe", instance=iid, rate_hz=0)
        await self.c.ok("step", instance=iid, n=5)
        await self.c.wait_state(lambda s: s["instance"] == iid and s["step"] == 5, what="step 5")
        await self.c.ok("step", instance=iid, n=3)
        s = await self.c.wait_state(lambda s: s["instance"] == iid and s["step"] == 8)
        self.assertAlmostEqual(s["t"], 8 * 0.001, places=9)
        await self.c.ok("reset", instance=iid)
        await self.c.wait_state(lambda s: s["instance"] == iid and s["step"] == 0 and
                                self.c.states[-1] is s, what="reset state")
        await self.c.ok("set_rtf", instance=iid, rtf=2.0)
        await self.c.ok("resume", instance=iid)
        await self.c.wait_state(lambda s: s["instance"] == iid and s["step"] > 20, what="running")
        await self.c.ok("pause", instance=iid)
        # Pause takes effect at the worker's next step boundary (engine.h),
        # which a loaded machine may take a while to reach: poll for it.
        deadline = time.monotonic() + 20
        while True:
            info = next(i for i in (await self.c.ok("list_instances"))["instances"]
                        if i["id"] == iid)
            if info["status"] == "paused":
                break
            self.assertLess(time.monotonic(), deadline, "not paused: %r" % info)
            await asyncio.sleep(0.05)
        self.assertEqual(info["rtf"], 2.0)
        r = await self.c.req("step", instance=iid, n=0)
        self.assertEqual(r["code"], "bad_request")
        await self.c.ok("lockstep", instance=iid, on=True, timeout=30)
        # The step it paused at (the last published state may still be on
        # its way to us, so not states[-1]).
        before = info["step"]
        await self.c.ok("step", instance=iid, n=4)
        await self.c.wait_state(lambda s: s["instance"] == iid and s["step"] == before + 4,
                                what="lock-step advance")
        await self.c.ok("lockstep", instance=iid, on=False)
        r = await self.c.req("lockstep", instance=iid)
        self.assertEqual(r["code"], "bad_request")
        await self.c.ok("destroy", instance=iid)

    async def test_one_spelling_each_and_the_old_ones_still_accepted(self):
        # rtf is the real-time factor, rate_hz a rate in Hz, lockstep one
        # word. The fieldsim.v1 spellings (set_rate/rate, lock_step,
        # subscribe rate) are still accepted and do the same.
        iid = await self.create(paused=True)
        r = await self.c.ok("subscribe", instance=iid, rate_hz=20, fields=["x"])
        self.assertEqual((r["rate_hz"], r["rate"]), (20, 20))
        r = await self.c.ok("subscribe", instance=iid, rate=10, fields=["x"])
        self.assertEqual(r["rate_hz"], 10)

        async def info():
            return next(i for i in (await self.c.ok("list_instances"))["instances"]
                        if i["id"] == iid)
        await self.c.ok("set_rtf", instance=iid, rtf=0.5)
        self.assertEqual((await info())["rtf"], 0.5)
        r = await self.c.ok("set_rate", instance=iid, rate=0.25)
        self.assertEqual(r["op"], "set_rtf")  # replies name the op one way
        self.assertEqual((await info())["rtf"], 0.25)
        r = await self.c.req("set_rtf", instance=iid, rtf=1, rate=1)
        self.assertEqual(r["code"], "bad_request")
        r = await self.c.req("set_rtf", instance=iid)
        self.assertEqual(r["code"], "bad_request")
        await self.c.ok("lockstep", instance=iid, on=True, timeout=30)
        i = await info()
        self.assertTrue(i["lockstep"])
        self.assertTrue(i["lock_step"])  # the old key, until the next version
        await self.c.ok("lock_step", instance=iid, on=False)
        self.assertFalse((await info())["lockstep"])
        await self.c.ok("destroy", instance=iid)

    async def test_new_subscriber_of_paused_instance_gets_the_latest_state(self):
        # A paused instance publishes nothing new; a subscriber that arrives
        # later still gets its state at once (the engine's snapshot).
        iid = await self.create(paused=True)
        await self.c.ok("step", instance=iid, n=7)
        deadline = time.monotonic() + 20
        while True:
            info = next(i for i in (await self.c.ok("list_instances"))["instances"]
                        if i["id"] == iid)
            if info["status"] == "paused" and info["step"] == 7:
                break
            self.assertLess(time.monotonic(), deadline, "step batch not done: %r" % info)
            await asyncio.sleep(0.05)
        late = await Client.connect(self.host)
        await late.ok("subscribe", instance=iid, rate_hz=1, fields=["x"])
        s = await late.wait_state(lambda s: s["instance"] == iid, timeout=20,
                                  what="a state for the new subscriber")
        self.assertEqual(s["step"], 7)
        self.assertAlmostEqual(s["t"], 7 * 0.001, places=9)
        await late.close()
        await self.c.ok("destroy", instance=iid)

    async def test_command_moves_the_cart(self):
        iid = await self.create()
        r = await self.c.req("command", instance=iid, seq=1, fields={"force": 1.0})
        self.assertEqual(r["code"], "no_lease")
        await self.c.ok("take_control", instance=iid)
        await self.c.ok("subscribe", instance=iid, rate_hz=100, fields=["v", "brakes"])
        r = await self.c.ok("command", instance=iid, seq=1, fields={"force": 50.0})
        self.assertEqual(r["seq"], 1)
        s = await self.c.wait_state(lambda s: s["seq"] >= 1 and s["fields"]["v"] > 0.05,
                                    what="cart moving forward")
        self.assertEqual(set(s["fields"]), {"v", "brakes"})
        self.assertLess(s["fields"]["v"], 50.0 / CART_DAMPING)  # terminal speed bound
        await self.c.ok("command", instance=iid, seq=2, events=["brake"], fields={"force": 0.0})
        s = await self.c.wait_state(lambda s: s["seq"] >= 2)
        self.assertEqual(s["fields"]["brakes"], 1)
        self.assertLessEqual(abs(s["fields"]["v"]), 0.05)
        await self.c.ok("command", instance=iid, seq=3, fields={"force": -50.0, "target": [1, 2]})
        await self.c.wait_state(lambda s: s["seq"] >= 3 and s["fields"]["v"] < -0.05,
                                what="cart moving backward")
        # seq must increase; a stale one is refused and changes nothing
        r = await self.c.req("command", instance=iid, seq=3, fields={"force": 50.0})
        self.assertEqual(r["code"], "bad_request")
        await self.c.ok("release_control", instance=iid)
        r = await self.c.req("command", instance=iid, seq=9, fields={"force": 1.0})
        self.assertEqual(r["code"], "no_lease")
        r = await self.c.req("release_control", instance=iid)
        self.assertEqual(r["code"], "no_lease")
        await self.c.ok("destroy", instance=iid)

    async def test_param_override_survives_the_first_command(self):
        # The forwarder command carries tree_mass. An instance created with a
        # tree_mass override must still carry it after an operator's first
        # command that does not mention it (the command starts from the
        # instance's own hold, not from default parameters).
        r = await self.c.ok("create", model="forwarder", params={"tree_mass": 500.0},
                            options={"publish_hz": 0, "rtf": 0})
        iid = r["instance"]
        await self.c.ok("take_control", instance=iid)
        await self.c.ok("subscribe", instance=iid, rate_hz=0, fields=["tree_mass"])
        s = await self.c.wait_state(lambda s: True, what="a first state")
        self.assertEqual(s["fields"]["tree_mass"], 500.0)
        await self.c.ok("command", instance=iid, seq=1, fields={"axis": [0.2, 0.0, 0.0]})
        s = await self.c.wait_state(lambda s: s["seq"] >= 1, what="the command applied")
        self.assertEqual(s["fields"]["tree_mass"], 500.0)
        await self.c.ok("destroy", instance=iid)

    async def test_own_commands_are_echoed_off_schedule(self):
        # A 0.2 Hz subscription would deliver one state per 5 s; the lease
        # holder still sees each of its commands applied, one state each.
        iid = await self.create()
        await self.c.ok("take_control", instance=iid)
        await self.c.ok("subscribe", instance=iid, rate_hz=0.2, fields=["x"])
        await self.c.wait_state(lambda s: s["instance"] == iid, what="first state")
        for seq in (1, 2, 3):
            await self.c.ok("command", instance=iid, seq=seq, fields={"force": float(seq)})
            # Before the 5 s period comes round (margin for a loaded machine).
            await self.c.wait_state(lambda s, seq=seq: s["seq"] >= seq, timeout=4.0,
                                    what="state applying seq %d" % seq)
        await self.c.ok("destroy", instance=iid)

    async def test_subscription_field_set_and_unsubscribe(self):
        iid = await self.create()
        r = await self.c.req("subscribe", instance=iid, fields=["x", "nope"])
        self.assertEqual(r["code"], "bad_field")
        r = await self.c.ok("subscribe", instance=iid, rate_hz=50, fields=["x"])
        self.assertEqual(r["fields"], ["x"])
        s = await self.c.wait_state(lambda s: s["instance"] == iid)
        self.assertEqual(list(s["fields"]), ["x"])
        for k in ("step", "t", "seq"):
            self.assertIn(k, s)
        await self.c.ok("subscribe", instance=iid, rate_hz=50)  # update: every field
        s = await self.c.wait_state(lambda s: s["instance"] == iid and len(s["fields"]) == 5)
        self.assertEqual(s["fields"]["target"], [0.0, 0.0])
        await self.c.ok("unsubscribe", instance=iid)
        n = len(self.c.states)
        await asyncio.sleep(0.3)
        self.assertEqual(len(self.c.states), n, "states after unsubscribe")
        r = await self.c.req("unsubscribe", instance=iid)
        self.assertEqual(r["code"], "not_found")
        r = await self.c.req("subscribe", instance="999999")
        self.assertEqual(r["code"], "not_found")
        await self.c.ok("destroy", instance=iid)

    async def test_subscription_rate(self):
        # Publication at 1 kHz (every step), subscription at 20 Hz: the
        # sim-time spacing of delivered states reflects the asked rate.
        iid = await self.create(publish_hz=0)
        await self.c.ok("subscribe", instance=iid, rate_hz=20, fields=["x"])
        await self.c.wait_for(lambda: len([s for s in self.c.states if s["instance"] == iid]) >= 8,
                              what="8 states")
        ts = [s["t"] for s in self.c.states if s["instance"] == iid]
        gaps = sorted(b - a for a, b in zip(ts, ts[1:]))
        self.assertGreater(gaps[len(gaps) // 2], 0.5 / 20)  # median spacing ~ 1/20 s
        await self.c.ok("destroy", instance=iid)

    async def test_destroy_notifies_subscribers(self):
        iid = await self.create()
        await self.c.ok("subscribe", instance=iid)
        await self.c.ok("destroy", instance=iid)
        await self.c.wait_for(lambda: any(e["event"] == "instance_gone" and e["instance"] == iid
                                          for e in self.c.events), what="instance_gone")

    async def test_malformed_and_wrong_types(self):
        iid = await self.create(paused=True)
        await self.c.ok("take_control", instance=iid)
        await self.c.ok("subscribe", instance=iid, rate_hz=0)
        await self.c.ok("command", instance=iid, seq=5, fields={"force": 1.0})
        cases = [
            ("{not json", "bad_json"),
            ("[1, 2]", "bad_json"),
            ('"hello"', "bad_json"),
            ('{"op": 5}', "bad_request"),
            ('{"id": 1}', "bad_request"),
            ('{"op": "fly", "id": 3}', "unknown_op"),
            ('{"op": "ping", "id": [1]}', "bad_request"),
            ('{"op": "subscribe"}', "bad_request"),
            ('{"op": "subscribe", "instance": []}', "bad_request"),
            ('{"op": "subscribe", "instance": "%s", "rate_hz": "fast"}' % iid, "bad_request"),
            ('{"op": "subscribe", "instance": "%s", "rate_hz": -1}' % iid, "bad_request"),
            ('{"op": "subscribe", "instance": "%s", "rate_hz": 5, "rate": 5}' % iid,
             "bad_request"),
            ('{"op": "step", "instance": "%s", "n": 1.5}' % iid, "bad_request"),
            ('{"op": "command", "instance": "%s", "seq": "x"}' % iid, "bad_request"),
            ('{"op": "command", "instance": "%s", "seq": 6, "fields": {"force": "big"}}' % iid,
             "bad_request"),
            ('{"op": "command", "instance": "%s", "seq": 6, "fields": {"force": 1e400}}' % iid,
             "bad_json"),
            ('{"op": "command", "instance": "%s", "seq": 6, "fields": {"target": [1]}}' % iid,
             "bad_request"),
            ('{"op": "command", "instance": "%s", "seq": 6, "fields": {"brake": -1}}' % iid,
             "bad_request"),
            ('{"op": "command", "instance": "%s", "seq": 6, "fields": {"warp": 1}}' % iid,
             "bad_field"),
            ('{"op": "command", "instance": "%s", "seq": 6, "events": ["force"]}' % iid,
             "bad_field"),
            ('{"op": "command", "instance": "%s", "seq": 6, "fields": {"force": 2}, '
             '"fields": {"force": 3}}' % iid, "bad_json"),
            ('{"op": "watch", "on": "yes"}', "bad_request"),
        ]
        for text, code in cases:
            n = len(self.c.others)
            await self.c.send_raw(text)
            await self.c.wait_for(lambda: len(self.c.others) > n, what="error for " + text)
            e = self.c.others[-1]
            self.assertEqual((e["type"], e["code"]), ("error", code), text)
            self.assertTrue(e["message"])
        await self.c.ws.send(b"\x00\x01binary")
        await self.c.wait_for(lambda: self.c.others[-1]["code"] == "unsupported", what="binary")
        # The instance was never touched: still at the command of seq 5.
        await self.c.ok("step", instance=iid, n=1)
        s = await self.c.wait_state(lambda s: s["step"] == 1)
        self.assertEqual(s["seq"], 5)
        info = next(i for i in (await self.c.ok("list_instances"))["instances"] if i["id"] == iid)
        self.assertEqual(info["cmd_seq"], 5)
        await self.c.ok("destroy", instance=iid)

    async def test_oversized_frame_closes_1009(self):
        c = await Client.connect(self.host)
        await c.send_raw(json.dumps({"op": "ping", "pad": "x" * 70000}))
        await c.wait_for(lambda: c.ws.closed, what="close")
        self.assertEqual(c.ws.close_code, 1009)
        await self.c.ok("ping")  # the server and other clients are fine

    async def test_large_message_below_the_limit_is_fine(self):
        # 20 kB arrives in several lws fragments; it is reassembled and parsed.
        r = await self.c.ok("ping", t=3.0, pad="y" * 20000)
        self.assertEqual(r["t"], 3.0)

    async def test_invalid_utf8_closes_1007(self):
        raw = RawClient(self.host.port)
        raw.send_frame(json.dumps({"op": "hello"}))
        raw.send_frame(b'{"op": "ping", "x": "\xff\xfe"}')
        data = b""
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:  # until the server's close frame is in
            chunk, eof = raw.read_all(0.1)
            data += chunk
            i = data.rfind(b"\x88")
            if eof or (i >= 0 and len(data) >= i + 4):
                break
        raw.close()
        i = data.rfind(b"\x88")  # the server's close frame: 0x88, length, code
        self.assertGreaterEqual(i, 0, "no close frame")
        self.assertEqual(int.from_bytes(data[i + 2:i + 4], "big"), 1007)
        await self.c.ok("ping")

    async def test_resume_gets_subscription_and_lease_back(self):
        iid = await self.create()
        c = await Client.connect(self.host)
        await c.ok("take_control", instance=iid)
        await c.ok("subscribe", instance=iid, rate_hz=50, fields=["v"])
        await c.ok("command", instance=iid, seq=1, fields={"force": 30.0})
        sid = c.session
        await self.c.ok("subscribe", instance=iid, rate_hz=100, fields=["v"])
        peak = (await self.c.wait_state(lambda s: s["seq"] >= 1 and s["fields"]["v"] > 0.2,
                                        what="pushed"))["fields"]["v"]
        c.ws.transport.abort()  # vanish without a close handshake
        # While it is away its machine is commanded neutral: the cart coasts down.
        await self.c.wait_state(lambda s: s["fields"]["v"] < 0.8 * peak, timeout=20.0,
                                what="neutral command after the disconnect")
        r = await self.c.req("take_control", instance=iid)
        self.assertEqual(r["code"], "lease_held")  # kept for the grace period
        c2 = await Client.connect(self.host, session=sid)
        h = c2.hello
        self.assertTrue(h["resumed"])
        self.assertEqual(h["session"], sid)
        self.assertEqual(h["subscriptions"], [iid])
        self.assertEqual(h["leases"], [iid])
        await c2.wait_state(lambda s: s["instance"] == iid, what="states without resubscribing")
        # The client's sequence goes on where it left off (the neutral command
        # sent while it was away did not use up a number of its own).
        await c2.ok("command", instance=iid, seq=2, fields={"force": 30.0})
        await c2.wait_state(lambda s: s["seq"] >= 2 and s["fields"]["v"] > 0.05)
        await c2.close()
        c3 = await Client.connect(self.host, session="0" * 32)
        self.assertFalse(c3.hello["resumed"])
        await c3.close()
        await self.c.ok("destroy", instance=iid)

    async def test_lease_ends_after_grace(self):
        iid = await self.create()
        c = await Client.connect(self.host)
        await c.ok("take_control", instance=iid)
        await c.close()
        await self.c.wait_for(lambda: True)
        deadline = time.monotonic() + 30  # grace 3 s; generous for a loaded machine
        while True:
            r = await self.c.req("take_control", instance=iid)
            if r["type"] == "reply" or time.monotonic() > deadline:
                break
            await asyncio.sleep(0.25)
        self.assertEqual(r["type"], "reply", "lease not released after the grace period")
        await self.c.ok("destroy", instance=iid)

    async def test_expired_session_releases_a_lock_step_instance(self):
        # A lock-step controller that vanishes: once its grace period is over
        # the instance falls back to running (long before its own 60 s
        # lock-step timeout would have done it).
        iid = await self.create()
        c = await Client.connect(self.host)
        await c.ok("take_control", instance=iid)
        await self.c.ok("lockstep", instance=iid, on=True, timeout=60)
        await c.ok("step", instance=iid, n=2)  # the lease holder may step
        c.ws.transport.abort()
        deadline = time.monotonic() + 30  # grace 3 s; generous for a loaded machine
        while True:
            info = next(i for i in (await self.c.ok("list_instances"))["instances"]
                        if i["id"] == iid)
            if info["status"] == "running" and not info["lockstep"]:
                break
            self.assertLess(time.monotonic(), deadline, "still in lock-step: %r" % info)
            await asyncio.sleep(0.25)
        await self.c.ok("destroy", instance=iid)

    async def test_http_endpoints(self):
        st, ctype, body = self.host.http("/healthz")
        self.assertEqual((st, body), (200, "ok\n"))
        st, ctype, body = self.host.http("/")
        self.assertEqual(st, 200)
        self.assertIn("text/html", ctype)
        self.assertIn("<html", body.lower())
        m = self.host.metrics()
        # labelled by machine and server; no instances here, so the family alone
        self.assertIn("# TYPE fieldsim_instances gauge", self.host.http("/metrics")[2])
        for k in ("fieldsim_gateway_clients",
                  "fieldsim_gateway_messages_in_total", "fieldsim_gateway_messages_out_total",
                  "fieldsim_gateway_state_drops_total", "fieldsim_late_steps_total",
                  'fieldsim_gateway_command_to_state_seconds_bucket{le="+Inf"}'):
            self.assertIn(k, m)
        self.assertGreaterEqual(m["fieldsim_gateway_clients"], 1)
        before = m["fieldsim_gateway_messages_in_total"]
        for _ in range(5):
            await self.c.ok("ping")
        self.assertGreaterEqual(self.host.metrics()["fieldsim_gateway_messages_in_total"],
                                before + 5)
        import urllib.error
        with self.assertRaises(urllib.error.HTTPError):
            self.host.http("/../../etc/passwd")

    async def test_origin_allow_list(self):
        bad = RawClient(self.host.port, origin="http://evil.example")
        self.assertNotEqual(bad.status, 101)
        bad.close()
        good = RawClient(self.host.port, origin="http://127.0.0.1:%d" % self.host.port)
        self.assertEqual(good.status, 101)
        good.close()

    async def test_slow_client_is_bounded_and_does_not_slow_others(self):
        # Eight instances publishing every step (1 kHz); the slow client
        # subscribes to all at 1 kHz and never reads, so the kernel buffers
        # fill (about 2 MB on loopback) and the gateway must coalesce.
        ids = [await self.create(publish_hz=0) for _ in range(8)]
        # One state as the slow client is sent it (every field): what each
        # state would cost a queue that kept them all.
        await self.c.ok("subscribe", instance=ids[1], rate_hz=50)
        one = await self.c.wait_state(lambda s: s["instance"] == ids[1])
        await self.c.ok("unsubscribe", instance=ids[1])
        state_bytes = len(json.dumps(one, separators=(",", ":")))
        fast = await Client.connect(self.host)
        await fast.ok("subscribe", instance=ids[0], rate_hz=50, fields=["x"])
        await asyncio.sleep(1.0)
        baseline = len(fast.states)
        slow = RawClient(self.host.port, rcvbuf=4096)
        slow.send_frame(json.dumps({"op": "hello"}))
        for iid in ids:
            slow.send_frame(json.dumps({"op": "subscribe", "instance": iid, "rate_hz": 1000}))

        def drops():
            return self.host.metrics()["fieldsim_gateway_state_drops_total"]

        async def until_coalesced(n, what, timeout):
            # Polled every 0.2 s: each poll is a blocking /metrics request
            # (a 10 ms poll kept the loaded service thread busy enough under
            # ASan that one answer took over urllib's 5 s).
            since = drops()
            deadline = time.monotonic() + timeout
            while drops() - since < n:
                if time.monotonic() > deadline:
                    self.fail("timed out waiting for " + what)
                await asyncio.sleep(0.2)
        await until_coalesced(1000, "the stalled client's states being coalesced", 30)
        # From here on the stalled client holds all the gateway lets it: one
        # unsent state per subscription (latest wins) and its replies (at
        # most send_queue_bytes), so what the host holds must stop growing.
        # Measured as the host's live heap (Host.heap_bytes), not its RSS:
        # under ASan, freed blocks wait in a quarantine and fresh heap pages
        # bring shadow pages, which moved RSS past a 1 MiB bound now and then
        # with no change in what the gateway held. The live heap differs
        # between two moments only by what is in flight at each (a state
        # being encoded, the encodings cached per instance and field set,
        # the fast client's frame, the last /metrics answer): within 12 KiB
        # in the plain build and under ASan, measured; IN_FLIGHT allows five
        # times that. A queue that kept what the gateway coalesces grew by
        # 1.4-1.7 MiB over the same window (checked by breaking the slot).
        IN_FLIGHT = 64 << 10
        heap0, drops1, n0 = self.host.heap_bytes(), drops(), len(fast.states)
        await asyncio.sleep(1.0)
        during = len(fast.states) - n0
        # Long enough for a growing queue to show: until the states coalesced
        # in the window would, had they been queued, take 16 x IN_FLIGHT
        # (without their allocation overhead, so a queue grows faster still).
        await until_coalesced(16 * IN_FLIGHT // state_bytes, "1 MiB of states coalesced", 60)
        grown = self.host.heap_bytes() - heap0
        m = self.host.metrics()
        self.assertLess(grown, IN_FLIGHT, "the heap grew while a client stalled (%d bytes, "
                        "%d states coalesced meanwhile)" % (grown, m[
                            "fieldsim_gateway_state_drops_total"] - drops1))
        self.assertLess(m["fieldsim_gateway_queued_bytes"], 1 << 20)
        # A gateway blocked by the stalled client would deliver nothing; allow
        # for a loaded test machine with a wide margin.
        self.assertGreaterEqual(during, baseline // 4, "the fast client was slowed down")
        slow.close()
        await fast.close()
        for iid in ids:
            await self.c.ok("destroy", instance=iid)


class Roles(unittest.IsolatedAsyncioTestCase):
    TOKENS = [{"token": "obs-token", "role": "observer"},
              {"token": "op-token", "role": "operator", "name": "op1"},
              {"token": "op2-token", "role": "operator", "name": "op2"},
              {"token": "admin-token", "role": "admin"}]

    @classmethod
    def setUpClass(cls):
        cls.host = Host(HOST_BIN, {"tokens": cls.TOKENS, "session_grace_s": 0})

    @classmethod
    def tearDownClass(cls):
        assert cls.host.close() == 0

    async def test_tokens_and_roles(self):
        bad = await Client.connect(self.host, token="wrong")
        self.assertEqual(bad.hello["code"], "unauthenticated")
        await bad.close()
        none = await Client.connect(self.host)
        self.assertEqual(none.hello["code"], "unauthenticated")
        await none.close()
        admin = await Client.connect(self.host, token="admin-token")
        obs = await Client.connect(self.host, token="obs-token")
        op = await Client.connect(self.host, token="op-token")
        op2 = await Client.connect(self.host, token="op2-token")
        self.assertFalse(admin.hello["local_mode"])
        self.assertEqual([c.hello["role"] for c in (admin, obs, op)],
                         ["admin", "observer", "operator"])
        iid = (await admin.ok("create", model="testcart", options=cart_options()))["instance"]
        for c, op_name, args in [(obs, "create", {"model": "testcart"}),
                                 (op, "create", {"model": "testcart"}),
                                 (obs, "take_control", {"instance": iid}),
                                 (obs, "command", {"instance": iid, "seq": 1}),
                                 (op, "pause", {"instance": iid}),
                                 (op, "destroy", {"instance": iid}),
                                 (op, "set_rtf", {"instance": iid, "rtf": 2}),
                                 (op, "step", {"instance": iid, "n": 1}),
                                 (op, "take_control", {"instance": iid, "force": True})]:
            r = await c.req(op_name, **args)
            self.assertEqual((r["type"], r["code"]), ("error", "forbidden"), op_name)
        await obs.ok("subscribe", instance=iid, fields=["v"])
        await obs.ok("list_instances")
        await op.ok("take_control", instance=iid)
        r = await op2.req("take_control", instance=iid)
        self.assertEqual(r["code"], "lease_held")
        await op.ok("command", instance=iid, seq=1, fields={"force": 40.0})
        await obs.wait_state(lambda s: s["seq"] >= 1 and s["fields"]["v"] > 0.05,
                             what="observer sees the operator's command")
        r = await op2.req("command", instance=iid, seq=1, fields={"force": -40.0})
        self.assertEqual(r["code"], "no_lease")
        # Lease ends on disconnect (grace 0 here).
        await op.close()
        await op2.wait_for(lambda: True)
        deadline = time.monotonic() + 20
        while (r := await op2.req("take_control", instance=iid))["type"] != "reply":
            self.assertLess(time.monotonic(), deadline, "lease survived the disconnect")
            await asyncio.sleep(0.1)
        await admin.ok("take_control", instance=iid, force=True)  # admin takeover
        r = await op2.req("command", instance=iid, seq=2, fields={"force": 1.0})
        self.assertEqual(r["type"], "error")
        await admin.ok("destroy", instance=iid)
        for c in (admin, obs, op2):
            await c.close()


class Limits(unittest.IsolatedAsyncioTestCase):
    async def test_rate_limit_then_close_1008(self):
        host = Host(HOST_BIN, {"limits": {"rate_per_s": 20, "burst": 10}})
        try:
            c = await Client.connect(host)
            for _ in range(15):  # burst 10: about 5 over
                await c.send_raw('{"op": "ping"}')
            await c.wait_for(lambda: any(m.get("code") == "rate_limited" for m in c.others),
                             what="rate_limited")
            # Keep flooding: cut off with 1008. The server closes with our
            # flood unread in its socket, so the kernel may turn the close
            # into a reset (1006 here); the server's count says which it was.
            before = host.metrics()['fieldsim_gateway_closed_total{reason="policy"}']
            try:
                for _ in range(200):
                    await c.send_raw('{"op": "ping"}')
            except websockets.ConnectionClosed:
                pass
            await c.wait_for(lambda: c.ws.closed, what="close")
            self.assertIn(c.ws.close_code, (1008, 1006))
            self.assertEqual(host.metrics()['fieldsim_gateway_closed_total{reason="policy"}'], before + 1)
            c2 = await Client.connect(host)
            await c2.ok("ping")
            await c2.close()
        finally:
            self.assertEqual(host.close(), 0)

    async def test_dead_peer_is_closed_by_ping_timeout(self):
        host = Host(HOST_BIN, {"ping_s": 1, "hangup_s": 2})
        try:
            raw = RawClient(host.port)
            raw.send_frame(json.dumps({"op": "hello"}))
            # Reads, but never answers a ping (closed after about 3 s; the
            # wait ends at the close, so a long bound costs nothing).
            data, eof = raw.read_all(30.0)
            self.assertTrue(eof, "a peer that never pongs stays connected")
            self.assertIn(b"fieldsim.v1", data)
            raw.close()
        finally:
            self.assertEqual(host.close(), 0)

    async def test_shutdown_closes_clients_1001(self):
        host = Host(HOST_BIN, {})
        c = await Client.connect(host)
        self.assertEqual(host.close(), 0)
        await c.wait_for(lambda: c.ws.closed, what="close")
        self.assertEqual(c.ws.close_code, 1001)

    async def test_non_loopback_without_tokens_refused(self):
        proc = subprocess.run([HOST_BIN, "--config", json.dumps({"port": 0, "bind": "0.0.0.0"}),
                               "--timeout", "5"], stdin=subprocess.DEVNULL,
                              capture_output=True, timeout=20)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn(b"tokens", proc.stderr)


@unittest.skipUnless(shutil.which("openssl"), "openssl not installed")
class Tls(unittest.IsolatedAsyncioTestCase):
    async def test_wss(self):
        d = tempfile.mkdtemp()
        cert, key = os.path.join(d, "c.pem"), os.path.join(d, "k.pem")
        subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                        "-subj", "/CN=127.0.0.1", "-keyout", key, "-out", cert],
                       check=True, capture_output=True)
        host = Host(HOST_BIN, {"tls": {"cert": cert, "key": key}})
        try:
            c = await Client.connect(host)
            self.assertEqual(c.hello["type"], "reply")
            await c.ok("ping")
            await c.close()
            with self.assertRaises(Exception):
                await websockets.connect("ws://127.0.0.1:%d/" % host.port,
                                         subprotocols=["fieldsim.v1"], open_timeout=3)
        finally:
            self.assertEqual(host.close(), 0)
            shutil.rmtree(d)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", required=True)
    args, rest = ap.parse_known_args()
    HOST_BIN = args.host
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
