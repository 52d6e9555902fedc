#!/usr/bin/env python3
"""The gateway's DDS backend: `fieldsimd --gateway-only` (no local engine)
drives a separate `fieldsimd --no-gateway` over DDS, on loopback and a
private DDS domain. A WebSocket client (python3-websockets) creates a
forwarder on the remote server, commands it, and sees it move.
"""
import argparse
import asyncio
import os
import signal
import subprocess
import sys
import time
import unittest
import urllib.request

import json
import socket
import struct

from gwclient import Client, Host, RawClient, gateway_port
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from fs_domain import private_domain  # noqa: E402

FIELDSIMD = None
HOST_BIN = None
SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")


class GatewayOnly(unittest.IsolatedAsyncioTestCase):
    @classmethod
    def setUpClass(cls):
        env = dict(os.environ)
        env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(os.path.join(SRC, "config", "cyclonedds.xml"))
        dom = str(private_domain())
        cls.server = subprocess.Popen([FIELDSIMD, "--domain", dom, "--no-gateway", "--workers", "1"],
                                      env=env, stdin=subprocess.DEVNULL, stderr=subprocess.PIPE)
        try:
            cls.gw = subprocess.Popen([FIELDSIMD, "--domain", dom, "--gateway-only", "--port", "0"],
                                      env=env, stdin=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                      cwd=SRC)
        except OSError:
            cls.gw = cls.server  # tearDownClass stops the server, which would outlive us
            cls.tearDownClass()
            raise
        cls.port = gateway_port(cls.gw)
        if cls.port is None:
            cls.tearDownClass()
            raise RuntimeError("the gateway-only fieldsimd did not start")

        class H:  # what gwclient.Client needs of a host
            scheme = "ws"
            url = "ws://127.0.0.1:%d/" % cls.port
        cls.host = H()

    @classmethod
    def tearDownClass(cls):
        for p in (cls.gw, cls.server):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()

    async def poll(self, c, op, pred, what, timeout=20.0, **args):
        deadline = time.monotonic() + timeout
        while True:
            r = await c.ok(op, **args)
            if pred(r):
                return r
            self.assertLess(time.monotonic(), deadline, "timed out waiting for " + what)
            await asyncio.sleep(0.2)

    async def test_remote_override_survives_the_first_command(self):
        # Over DDS a command is a whole struct: the gateway starts a lease from
        # the instance's own starting command (its overrides, from the
        # directory), so a tree_mass override is not lost at the first command.
        c = await Client.connect(self.host)
        await self.poll(c, "list_servers", lambda r: len(r["servers"]) == 1, "the server")
        r = await c.ok("create", model="forwarder", params={"tree_mass": 400.0},
                       options={"publish_hz": 100})
        iid = r["instance"]
        await self.poll(c, "list_instances",
                        lambda r: any(i["id"] == iid for i in r["instances"]), "the instance")
        await c.ok("subscribe", instance=iid, rate_hz=50, fields=["tree_mass"])
        s = await c.wait_state(lambda s: s["instance"] == iid, timeout=10, what="a state")
        self.assertEqual(s["fields"]["tree_mass"], 400.0)
        await c.ok("take_control", instance=iid)
        await c.ok("command", instance=iid, seq=1, fields={"axis": [0.2, 0, 0]})
        s = await c.wait_state(lambda s: s["instance"] == iid and s["seq"] >= 1, timeout=10,
                               what="the command applied")
        self.assertEqual(s["fields"]["tree_mass"], 400.0)
        await c.ok("destroy", instance=iid)
        await c.close()

    async def test_instance_usable_as_soon_as_created(self):
        """A remote create is answered by its server before its directory
        entry (InstanceInfo) is written, and the two travel on different
        topics. A client that got the instance's id must be able to use it at
        once: list it, subscribe to it, take its lease. Ten creates, each
        followed at once by those requests, with no polling in between."""
        c = await Client.connect(self.host)
        await self.poll(c, "list_servers", lambda r: len(r["servers"]) == 1, "the server")
        made = []
        try:
            for _ in range(10):
                iid = (await c.ok("create", model="forwarder",
                                  params={"control": "joystick"}))["instance"]
                made.append(iid)
                listed = [i["id"] for i in (await c.ok("list_instances"))["instances"]]
                self.assertIn(iid, listed, "the instance its create named is not listed")
                await c.ok("subscribe", instance=iid, rate_hz=50, fields=["q"])
                await c.ok("take_control", instance=iid)
                await c.ok("release_control", instance=iid)  # a session holds at most 8
        finally:
            for iid in made:
                await c.req("destroy", instance=iid)
            await c.close()

    async def test_remote_lease_starts_from_the_live_hold(self):
        """Operator A uses the reset event and raises the boom of a remote
        set-point forwarder, then releases it: its server holds it, and the
        directory says so (InstanceInfo hold_reason / held_since). Operator B
        takes control and sends a first command that names no field: the
        gateway starts B's lease from the hold the server's lease reply
        carries (docs/dds.md, "Starting from the hold"), so nothing fires and
        nothing moves: no reset (which would put the arm back to its start
        pose and the set-point to the default pose), the set-point where A's
        hold left it, tree_mass kept. (From the initial state's hold, the
        counter 0 fired the reset A had used.)"""
        a = await Client.connect(self.host)
        await self.poll(a, "list_servers", lambda r: len(r["servers"]) == 1, "the server")
        r = await a.ok("create", model="forwarder",
                       params={"control": "setpoint", "tree_mass": 300.0},
                       options={"publish_hz": 50})
        iid = r["instance"]
        await self.poll(a, "list_instances",
                        lambda r: any(i["id"] == iid for i in r["instances"]), "the instance")
        fields = ["q", "setpoint", "tree_mass"]
        await a.ok("subscribe", instance=iid, rate_hz=50, fields=fields)
        await a.ok("take_control", instance=iid)
        sp_a = [0.6, 0.9, -1.6]
        await a.ok("command", instance=iid, seq=1, fields={"setpoint": sp_a}, events=["reset"])
        s = await a.wait_state(lambda s: s["instance"] == iid and s["seq"] >= 1, timeout=10,
                               what="A's command applied")
        t_a = s["t"]
        await a.wait_state(lambda s: s["instance"] == iid and s["t"] > t_a + 1.5, timeout=10,
                           what="A's arm on its way")
        row = await self.poll(a, "list_instances", lambda r: True, "a listing")
        mine = next(i for i in row["instances"] if i["id"] == iid)
        self.assertIsNone(mine["hold_reason"])
        await a.ok("release_control", instance=iid)
        row = await self.poll(a, "list_instances", lambda r: any(
            i["id"] == iid and i["hold_reason"] == "lease_released" for i in r["instances"]),
            "the remote hold in the directory")
        held_since = next(i for i in row["instances"] if i["id"] == iid)["held_since"]
        self.assertGreater(held_since, t_a)
        held = await a.wait_state(lambda s: s["instance"] == iid and s["t"] > held_since + 0.2,
                                  timeout=10, what="a state under the hold")
        sp_held = held["fields"]["setpoint"]
        self.assertGreater(sp_held[1], 0.5)  # the boom raised (the default set-point is -0.17)
        b = await Client.connect(self.host)
        await b.ok("subscribe", instance=iid, rate_hz=50, fields=fields)
        await b.ok("take_control", instance=iid)
        await b.ok("command", instance=iid, seq=1, fields={})
        first = await b.wait_state(lambda s: s["instance"] == iid and s["seq"] >= 1, timeout=10,
                                   what="B's first command applied")
        await b.wait_state(lambda s: s["instance"] == iid and s["t"] > first["t"] + 1.0,
                           timeout=10, what="a second under B's command")
        after = [s for s in b.states if s["instance"] == iid and s["t"] >= first["t"]]
        for st in after:
            self.assertEqual(st["fields"]["tree_mass"], 300.0)
            for j in range(3):
                # Not reset: the set-point stays within the drift of the held
                # pose (the hold's set-point is recomputed from the state at
                # the take), nowhere near the default pose.
                self.assertLess(abs(st["fields"]["setpoint"][j] - sp_held[j]), 0.05, st)
                self.assertLess(abs(st["fields"]["q"][j] - held["fields"]["q"][j]), 0.1, st)
        row = await self.poll(b, "list_instances", lambda r: any(
            i["id"] == iid and i["hold_reason"] is None for i in r["instances"]),
            "the instance driven again in the directory")
        await b.ok("release_control", instance=iid)
        await b.ok("destroy", instance=iid)
        await a.close()
        await b.close()

    async def test_drive_a_remote_forwarder(self):
        c = await Client.connect(self.host)
        self.assertEqual(c.hello["role"], "admin")
        await self.poll(c, "list_servers", lambda r: len(r["servers"]) == 1, "the server")
        await self.poll(c, "list_instances", lambda r: len(r["instances"]) >= 2,
                        "the booted instances")
        await c.ok("watch", on=True)
        r = await c.ok("create", model="forwarder", params={"control": "joystick"})
        iid = r["instance"]
        self.assertGreater(int(iid), 1 << 32)  # (server_id << 32) | local id
        await c.wait_for(lambda: c.directories and any(
            i["id"] == iid for i in c.directories[-1]["instances"]), timeout=10,
            what="the new instance in the directory")
        await c.ok("subscribe", instance=iid, rate_hz=50, fields=["q"])
        first = await c.wait_state(lambda s: s["instance"] == iid, timeout=10, what="a state")
        q0 = first["fields"]["q"][0]
        await c.ok("take_control", instance=iid)
        other = await Client.connect(self.host)
        r = await other.req("take_control", instance=iid)
        self.assertEqual(r["code"], "lease_held")  # arbitrated by the gateway
        r = await other.req("command", instance=iid, seq=1, fields={"axis": [1, 0, 0]})
        self.assertEqual(r["code"], "no_lease")
        await other.close()
        seq = 0
        deadline = time.monotonic() + 15
        while True:
            seq += 1
            await c.ok("command", instance=iid, seq=seq, fields={"axis": [0.8, 0.0, 0.0]})
            s = c.states[-1] if c.states else first
            if s["seq"] >= 1 and abs(s["fields"]["q"][0] - q0) > 0.01:
                break
            self.assertLess(time.monotonic(), deadline, "the swing did not move")
            await asyncio.sleep(0.05)
        await c.ok("command", instance=iid, seq=seq + 1, fields={"axis": [0, 0, 0]})
        await c.ok("pause", instance=iid)
        await c.wait_for(lambda: any(i["id"] == iid and i["status"] == "paused"
                                     for i in c.directories[-1]["instances"]), timeout=10,
                         what="paused in the directory")
        await c.ok("release_control", instance=iid)
        await c.ok("destroy", instance=iid)
        await c.wait_for(lambda: any(e["event"] == "instance_gone" for e in c.events), timeout=10,
                         what="instance_gone")
        await c.close()

    async def messages_in(self):
        """The gateway's count of messages read (HTTP on the service thread)."""
        def get():
            with urllib.request.urlopen("http://127.0.0.1:%d/metrics" % self.port,
                                        timeout=30) as r:
                for line in r.read().decode().splitlines():
                    if line.startswith("fieldsim_gateway_messages_in_total "):
                        return float(line.split()[1])
            return 0.0
        return await asyncio.to_thread(get)

    async def test_unanswered_request_does_not_stall_other_clients(self):
        """A request to a server nobody runs waits for its DDS timeout; the
        gateway keeps serving everyone else meanwhile, and still answers it."""
        a = await Client.connect(self.host)
        b = await Client.connect(self.host)
        ghost = str((0x7ffffff0 << 32) | 1)  # a server id no fieldsimd has
        before = await self.messages_in()
        slow = asyncio.ensure_future(a.req("pause", _timeout=60, instance=ghost))
        # Wait until the gateway has read the request (so it is being worked
        # on); /metrics is served by the same service thread, so with a
        # blocked thread this would only return after the DDS timeout.
        deadline = time.monotonic() + 30
        while await self.messages_in() < before + 1:
            self.assertLess(time.monotonic(), deadline, "the gateway did not read the request")
            await asyncio.sleep(0.02)
        a_after = asyncio.ensure_future(a.req("ping", _timeout=60, t=2.0))
        r = await b.req("ping", _timeout=60, t=1.0)
        self.assertEqual(r["type"], "reply")
        self.assertFalse(slow.done(), "the unanswered request finished before another "
                         "client's ping was answered (service thread blocked?)")
        err = await slow
        self.assertEqual(err["type"], "error")  # never dropped
        self.assertEqual(err["code"], "backend")
        # The asking client's own next request is answered after it, in order.
        self.assertEqual((await a_after)["type"], "reply")
        await a.close()
        await b.close()

    async def test_new_subscriber_of_paused_remote_instance_gets_a_state(self):
        c = await Client.connect(self.host)
        iid = (await c.ok("create", model="forwarder", params={"control": "joystick"}))["instance"]
        await self.poll(c, "list_instances", lambda r: any(i["id"] == iid for i in r["instances"]),
                        "the new instance")
        await c.ok("subscribe", instance=iid, rate_hz=50, fields=["q"])
        await c.wait_state(lambda s: s["instance"] == iid, timeout=20, what="a state")
        await c.ok("pause", instance=iid)
        await self.poll(c, "list_instances", lambda r: any(
            i["id"] == iid and i["status"] == "paused" for i in r["instances"]), "paused")
        step = (await self.poll(c, "list_instances", lambda r: True, "listing"))
        step = next(i["step"] for i in step["instances"] if i["id"] == iid)
        # A paused instance publishes nothing new: the late subscriber's
        # state can only be the one the gateway kept.
        late = await Client.connect(self.host)
        await late.ok("subscribe", instance=iid, rate_hz=10, fields=["q"])
        s = await late.wait_state(lambda s: s["instance"] == iid, timeout=20,
                                  what="a state for a new subscriber of a paused instance")
        # The latest published state: no older than what the first subscriber
        # saw, no newer than the step the server reports (it may have stepped
        # past its last publication before pausing).
        seen = max(x["step"] for x in c.states if x["instance"] == iid)
        self.assertGreaterEqual(s["step"], seen)
        self.assertLessEqual(s["step"], step)
        self.assertEqual(len(s["fields"]["q"]), 5)
        await late.close()
        await c.ok("destroy", instance=iid)
        await c.close()


class LocalAndDds(unittest.IsolatedAsyncioTestCase):
    """One gateway over a local engine and a DDS domain at once (what
    fieldsimd's in-process gateway gets when it is handed a DDS client)."""

    @classmethod
    def setUpClass(cls):
        env = dict(os.environ)
        env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(os.path.join(SRC, "config", "cyclonedds.xml"))
        dom = str(100 + (os.getpid() + 50) % 100)
        cls.server = subprocess.Popen([FIELDSIMD, "--domain", dom, "--no-gateway", "--workers", "1"],
                                      env=env, stdin=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.host = Host(HOST_BIN, {}, timeout=100, extra_args=["--dds-domain", dom], env=env)

    @classmethod
    def tearDownClass(cls):
        cls.host.close()
        cls.server.send_signal(signal.SIGTERM)
        cls.server.wait(timeout=30)

    async def test_local_and_remote_instances_side_by_side(self):
        c = await Client.connect(self.host)
        local = (await c.ok("create", model="testcart"))["instance"]
        self.assertLess(int(local), 1 << 32)
        deadline = time.monotonic() + 20
        while True:
            inst = (await c.ok("list_instances"))["instances"]
            remote = [i for i in inst if int(i["id"]) > (1 << 32)]
            # Instances (InstanceInfo) and servers (ServerInfo, published once
            # per directory period) are discovered independently: wait for both.
            servers = (await c.ok("list_servers"))["servers"]
            if len(remote) >= 2 and len(servers) >= 2:
                break
            self.assertLess(time.monotonic(), deadline, "remote instances/server not listed")
            await asyncio.sleep(0.2)
        self.assertIn(local, [i["id"] for i in inst])
        self.assertEqual(len(servers), 2)  # this process (no DDS server) + the remote one
        fw = next(i for i in remote if i["model"] == "forwarder")
        await c.ok("subscribe", instance=fw["id"], rate_hz=20, fields=["q"])
        await c.ok("subscribe", instance=local, rate_hz=20, fields=["x"])
        await c.wait_state(lambda s: s["instance"] == fw["id"], timeout=10, what="remote state")
        await c.wait_state(lambda s: s["instance"] == local, timeout=10, what="local state")
        await c.ok("take_control", instance=local)
        await c.ok("take_control", instance=fw["id"])
        await c.ok("command", instance=local, seq=1, fields={"force": 20.0})
        await c.ok("command", instance=fw["id"], seq=1, fields={"axis": [0, 0, 0]})
        await c.wait_state(lambda s: s["instance"] == local and s["seq"] >= 1 and
                           s["fields"]["x"] > 0, what="local cart pushed")
        await c.wait_state(lambda s: s["instance"] == fw["id"] and s["seq"] >= 1, timeout=10,
                           what="remote command applied")
        await c.ok("release_control", instance=fw["id"])
        await c.ok("destroy", instance=local)
        await c.close()


def read_frame(raw, timeout=10.0):
    """One unmasked server text frame from a RawClient's socket, as JSON."""
    raw.s.settimeout(timeout)
    buf = b""

    def need(n):
        nonlocal buf
        while len(buf) < n:
            chunk = raw.s.recv(65536)
            if not chunk:
                raise EOFError
            buf += chunk
    need(2)
    n, i = buf[1] & 0x7F, 2
    if n == 126:
        need(4)
        n, i = int.from_bytes(buf[2:4], "big"), 4
    need(i + n)
    return json.loads(buf[i:i + n])


def reset(raw):
    """Drop the connection with a TCP reset: the gateway notices it even
    while it is not reading from the socket (a request is pending)."""
    raw.s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    raw.s.close()


class AnswersWhileDetached(unittest.IsolatedAsyncioTestCase):
    """An answer from another server that arrives after the asking client's
    connection dropped is delivered after its session resumes; a created
    instance whose session ends instead is destroyed, not left behind."""

    @classmethod
    def setUpClass(cls):
        env = dict(os.environ)
        env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(os.path.join(SRC, "config", "cyclonedds.xml"))
        dom = str(100 + (os.getpid() + 25) % 100)
        cls.server = subprocess.Popen([FIELDSIMD, "--domain", dom, "--no-gateway", "--workers", "1"],
                                      env=env, stdin=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        cls.host = Host(HOST_BIN, {"session_grace_s": 2}, timeout=100,
                        extra_args=["--dds-domain", dom], env=env)

    @classmethod
    def tearDownClass(cls):
        cls.host.close()
        cls.server.send_signal(signal.SIGCONT)
        cls.server.send_signal(signal.SIGTERM)
        cls.server.wait(timeout=30)

    async def remote_server(self, c):
        deadline = time.monotonic() + 20
        while True:
            servers = [s for s in (await c.ok("list_servers"))["servers"] if s["name"] != "local"]
            if servers:
                return servers[0]["name"]
            self.assertLess(time.monotonic(), deadline, "remote server not listed")
            await asyncio.sleep(0.2)

    async def remote_count(self, c):
        return len([i for i in (await c.ok("list_instances"))["instances"]
                    if int(i["id"]) > (1 << 32)])

    def ask_then_drop(self, msg):
        """hello, send msg, wait until the gateway has read it, reset."""
        raw = RawClient(self.host.port)
        raw.send_frame(json.dumps({"op": "hello", "id": 1}))
        sid = read_frame(raw)["session"]
        before = self.host.metrics()["fieldsim_gateway_messages_in_total"]
        raw.send_frame(json.dumps(msg))
        deadline = time.monotonic() + 10
        while self.host.metrics()["fieldsim_gateway_messages_in_total"] < before + 1:
            self.assertLess(time.monotonic(), deadline, "the gateway did not read it")
            time.sleep(0.01)
        reset(raw)
        return sid

    async def test_answer_delivered_after_resume(self):
        ghost = str((0x7ffffff0 << 32) | 1)  # no server answers: error after the DDS timeout
        sid = self.ask_then_drop({"op": "pause", "instance": ghost, "id": 42})
        # The answer (error backend, after about 1 s) arrives while detached;
        # resuming later must still bring it. (Resuming earlier would get it
        # on the new connection directly: this wait only makes the test
        # meaningful, it cannot make it fail.)
        await asyncio.sleep(1.5)
        c = await Client.connect(self.host, session=sid)
        self.assertTrue(c.hello["resumed"])
        await c.wait_for(lambda: [m for m in c.others if m.get("id") == 42], timeout=10,
                         what="the answer to the request made before the drop")
        await asyncio.sleep(0.5)
        got = [m for m in c.others if m.get("id") == 42]
        self.assertEqual(len(got), 1)
        self.assertEqual((got[0]["type"], got[0]["code"]), ("error", "backend"))
        await c.close()

    async def test_orphan_instance_destroyed(self):
        c = await Client.connect(self.host)
        name = await self.remote_server(c)
        n0 = await self.remote_count(c)
        # Hold the remote server still so its reply comes after the drop.
        self.server.send_signal(signal.SIGSTOP)
        try:
            self.ask_then_drop({"op": "create", "model": "forwarder", "id": 7,
                                "options": {"server": name}})
            await asyncio.sleep(0.3)
        finally:
            self.server.send_signal(signal.SIGCONT)
        # Created for a session that is not coming back (grace 2 s): gone again.
        deadline = time.monotonic() + 30
        seen_more = False
        while True:
            n = await self.remote_count(c)
            seen_more |= n > n0
            if seen_more and n == n0:
                break
            self.assertLess(time.monotonic(), deadline,
                            "the orphan instance was left behind (%d -> %d)" % (n0, n))
            await asyncio.sleep(0.2)
        await c.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--host", required=True)
    args, rest = ap.parse_known_args()
    FIELDSIMD = os.path.abspath(args.fieldsimd)  # the gateway runs in SRC
    HOST_BIN = os.path.abspath(args.host)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
