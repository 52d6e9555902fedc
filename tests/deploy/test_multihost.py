#!/usr/bin/env python3
"""Several hosts on one LAN, for real: network namespaces joined by veth
pairs to a bridge (198.18.0.0/24, the benchmark range), every host running
config/cyclonedds-lan.xml as shipped.

  198.18.0.1  sim-a  fieldsimd --no-gateway --server-id 1
  198.18.0.2  sim-b  fieldsimd --no-gateway --server-id 2
  198.18.0.3  gw     fieldsimd --gateway-only (the WebSocket client runs here,
                     on the namespace's own loopback)
  198.18.0.4  ctl    fieldsim-shovel-cycle, a DDS controller

Checked: the WebSocket client lists both sim hosts' instances, leases one on
each, commands them and sees them move; the DDS controller on its own host
drives a third. Faults: sim-a SIGKILLed (its instances leave the directory
within a bound, its lease holder is told, sim-b keeps running); sim-b's link
down for longer than the DDS liveliness lease, then up (the directory
recovers by itself, nothing duplicated or stale); sim-a restarted (its new
instances appear). Prints (not asserted) the command-to-state latency
through the gateway to a remote host next to the same on one host.

The test creates and removes every namespace itself. It needs root; without
it, it says so and exits 77 (ctest: skipped).
"""
import argparse
import asyncio
import json
import os
import re
import signal
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "gateway"))

LEASE_S = 10.0   # Cyclone's default participant lease (cyclonedds-lan.xml keeps it)
GONE_BOUND_S = LEASE_S + 20.0  # lease expiry + directory period + gateway poll, generously
HOSTS = [("a", "198.18.0.1"), ("b", "198.18.0.2"), ("gw", "198.18.0.3"), ("ctl", "198.18.0.4")]


def sh(*cmd, check=True):
    return subprocess.run(cmd, check=check, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


class Lan:
    """The namespaces, named after this process so parallel runs do not meet."""

    def __init__(self):
        self.tag = "fs%d" % (os.getpid() % 100000)
        self.sw = self.tag + "-sw"
        self.ns = {h: "%s-%s" % (self.tag, h) for h, _ in HOSTS}

    def port(self, h):  # the switch side of a host's cable
        return "v%s%s" % (self.tag, h)

    def up(self):
        sh("ip", "netns", "add", self.sw)
        sh("ip", "-n", self.sw, "link", "add", "br0", "type", "bridge")
        # flood multicast (DDS discovery) without needing a querier
        sh("ip", "-n", self.sw, "link", "set", "br0", "type", "bridge", "mcast_snooping", "0")
        sh("ip", "-n", self.sw, "link", "set", "br0", "up")
        for h, addr in HOSTS:
            ns = self.ns[h]
            sh("ip", "netns", "add", ns)
            tmp = "t%s%s" % (self.tag, h)
            sh("ip", "link", "add", tmp, "type", "veth", "peer", "name", self.port(h))
            sh("ip", "link", "set", self.port(h), "netns", self.sw)
            sh("ip", "link", "set", tmp, "netns", ns)
            sh("ip", "-n", ns, "link", "set", tmp, "name", "eth0")
            sh("ip", "-n", ns, "addr", "add", addr + "/24", "dev", "eth0")
            sh("ip", "-n", ns, "link", "set", "eth0", "up")
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0")
            sh("ip", "-n", self.sw, "link", "set", self.port(h), "master", "br0")
            sh("ip", "-n", self.sw, "link", "set", self.port(h), "up")

    def cable(self, h, up):
        sh("ip", "-n", self.sw, "link", "set", self.port(h), "up" if up else "down")

    def down(self):
        for ns in list(self.ns.values()) + [self.sw]:
            pids = sh("ip", "netns", "pids", ns, check=False).stdout.split()
            for p in pids:
                try:
                    os.kill(int(p), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
            sh("ip", "netns", "del", ns, check=False)


class Proc:
    def __init__(self, lan, host, argv, env):
        self.log = open("/tmp/%s-%s.log" % (lan.ns[host], os.path.basename(argv[0])), "w+")
        self.p = subprocess.Popen(["ip", "netns", "exec", lan.ns[host]] + argv, env=env,
                                  stdin=subprocess.DEVNULL, stdout=self.log, stderr=subprocess.STDOUT)

    def wait_line(self, pattern, timeout=30):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.log.flush()
            self.log.seek(0)
            m = re.search(pattern, self.log.read())
            if m:
                return m
            if self.p.poll() is not None:
                break
            time.sleep(0.1)
        self.log.seek(0)
        raise AssertionError("no %r from %s:\n%s" % (pattern, self.p.args, self.log.read()))

    def stop(self, sig=signal.SIGTERM):
        if self.p.poll() is None:
            self.p.send_signal(sig)
            try:
                self.p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.p.kill()
                self.p.wait()


_seq = [0]


def next_seq():
    """Command sequence numbers: one increasing series for every instance."""
    _seq[0] += 1
    return _seq[0]


def server_of(iid):
    return int(iid) >> 32


async def poll(c, op, pred, what, timeout):
    deadline = time.monotonic() + timeout
    while True:
        r = await c.ok(op)
        if pred(r):
            return r, time.monotonic() - (deadline - timeout)
        assert time.monotonic() < deadline, "timed out (%.0f s) waiting for %s: %s" % (
            timeout, what, json.dumps(r)[:600])
        await asyncio.sleep(0.25)


async def swing_moves(c, iid, what, timeout=15):
    """Command the swing; wait for a state of iid that applied our command and moved."""
    base = next((s for s in reversed(c.states) if s["instance"] == iid), None)
    if base is None:
        base = await c.wait_state(lambda s: s["instance"] == iid, timeout=timeout,
                                  what="a state of " + what)
    q0 = base["fields"]["q"][0]
    first = None
    deadline = time.monotonic() + timeout
    while True:
        seq = next_seq()
        first = first or seq
        await c.ok("command", instance=iid, seq=seq, fields={"axis": [0.8, 0, 0]})
        s = next((s for s in reversed(c.states) if s["instance"] == iid), base)
        if s["seq"] >= first and abs(s["fields"]["q"][0] - q0) > 0.01:
            await c.ok("command", instance=iid, seq=next_seq(), fields={"axis": [0, 0, 0]})
            return
        assert time.monotonic() < deadline, what + ": the swing did not move"
        await asyncio.sleep(0.05)


async def latency(c, iid, n=60):
    """Command-to-state latency: send seq k, time until a state with seq >= k."""
    out = []
    for _ in range(n):
        seq = next_seq()
        t0 = time.monotonic()
        await c.ok("command", instance=iid, seq=seq, fields={"axis": [0, 0, 0]})
        # woken by each state (gwclient's new_state), not by polling
        while not any(s["instance"] == iid and s["seq"] >= seq for s in c.states[-8:]):
            c.new_state.clear()
            await asyncio.wait_for(c.new_state.wait(), 5)
        out.append(time.monotonic() - t0)
    return statistics.median(out) * 1e3, sorted(out)[int(0.95 * len(out)) - 1] * 1e3


async def drive(a):
    from gwclient import Client
    lan = Lan.__new__(Lan)
    lan.__dict__.update(json.loads(a.lan))
    env = dict(os.environ)
    env["CYCLONEDDS_URI"] = "file://" + os.path.join(a.src, "config", "cyclonedds-lan.xml")
    dom = str(a.domain)
    server = lambda h, sid: Proc(lan, h, [a.fieldsimd, "--no-gateway", "--server-id", str(sid),
                                          "--domain", dom, "--workers", "1"], env)
    procs = {"a": server("a", 1), "b": server("b", 2)}
    gw = Proc(lan, "gw", [a.fieldsimd, "--gateway-only", "--port", "0", "--domain", dom], env)
    others = []
    try:
        port = int(gw.wait_line(r"gateway http://127\.0\.0\.1:(\d+)/").group(1))

        class H:
            scheme = "ws"
            url = "ws://127.0.0.1:%d/" % port

        c = await Client.connect(H)
        r, _ = await poll(c, "list_servers", lambda r: len(r["servers"]) == 2, "both sim hosts", 40)
        # ServerInfo carries the CMake project version (given by CMake here)
        versions = {s["version"] for s in r["servers"]}
        assert versions == {a.version}, "ServerInfo versions %s, project %s" % (versions, a.version)
        r, _ = await poll(c, "list_instances", lambda r: {server_of(i["id"]) for i in r["instances"]}
                          >= {1, 2}, "both hosts' booted instances", 30)
        booted = {i["id"] for i in r["instances"]}
        names = {server_of(i["id"]): i["server"] for i in r["instances"]}
        print("multihost: %d booted instances on servers %s" % (len(booted), sorted(names)))

        own = {}
        for sid in (1, 2):
            iid = (await c.ok("create", model="forwarder", params={"control": "joystick"},
                              options={"server": names[sid]}))["instance"]
            assert server_of(iid) == sid, "created on server %d, asked %d" % (server_of(iid), sid)
            await c.ok("subscribe", instance=iid, rate=50, fields=["q"])
            await c.ok("take_control", instance=iid)
            own[sid] = iid
        for sid in (1, 2):
            await swing_moves(c, own[sid], "server %d" % sid)
        print("multihost: leased, commanded and saw move: %s" % own)

        # a DDS controller on its own host drives a third instance
        ctl = subprocess.run(["ip", "netns", "exec", lan.ns["ctl"], a.controller, "--domain", dom,
                              "--server", "2", "--cycles", "1"], env=env, timeout=120,
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        assert ctl.returncode == 0, "controller on its own host:\n" + ctl.stdout
        print("multihost: DDS controller on 198.18.0.4: " + ctl.stdout.strip().splitlines()[-1])

        # latency through the gateway to a remote host (benchmark only), on an
        # instance publishing at 1 kHz so the publication period does not hide it
        fast = (await c.ok("create", model="forwarder", params={"control": "joystick"},
                           options={"server": names[2], "publish_hz": 1000}))["instance"]
        await c.ok("subscribe", instance=fast, rate=1000, fields=["q"])
        await c.ok("take_control", instance=fast)
        remote = await latency(c, fast)
        await c.ok("destroy", instance=fast)

        # fault 1: SIGKILL sim-a
        t0 = time.monotonic()
        procs["a"].stop(signal.SIGKILL)
        _, _ = await poll(c, "list_instances", lambda r: all(server_of(i["id"]) != 1
                                                             for i in r["instances"]),
                          "sim-a's instances to leave", GONE_BOUND_S)
        gone_s = time.monotonic() - t0
        await c.wait_for(lambda: any(e.get("event") == "instance_gone" and e.get("instance") == own[1]
                                     for e in c.events), timeout=10,
                         what="the holder of sim-a's instance to be told")
        await swing_moves(c, own[2], "server 2 after sim-a died")
        print("multihost: sim-a killed: its instances left in %.1f s (bound %.0f s); "
              "the holder got instance_gone; sim-b unaffected" % (gone_s, GONE_BOUND_S))

        # fault 2: sim-b's cable out for longer than the lease, then back
        lan.cable("b", False)
        await asyncio.sleep(LEASE_S + 4)
        # the outage was real: past the lease, the gateway no longer lists sim-b
        r = await c.ok("list_instances")
        assert all(server_of(i["id"]) != 2 for i in r["instances"]), \
            "sim-b still listed %.0f s into its outage: %s" % (LEASE_S + 4, r["instances"])
        lan.cable("b", True)
        t0 = time.monotonic()

        def recovered(r):
            ids = [i["id"] for i in r["instances"]]
            return (len(ids) == len(set(ids)) and own[2] in ids
                    and all(server_of(i) == 2 for i in ids))
        r, _ = await poll(c, "list_instances", recovered, "sim-b back, once", 40)
        servers = (await c.ok("list_servers"))["servers"]
        assert len(servers) == 1, "stale servers after the link came back: %s" % servers
        # the lease is re-taken (the link loss may have expired it) and it moves again
        await c.req("take_control", instance=own[2])
        await c.ok("subscribe", instance=own[2], rate=50, fields=["q"])
        await swing_moves(c, own[2], "server 2 after the link came back", 30)
        print("multihost: sim-b link down %.0f s: directory recovered in %.1f s, %d instances, "
              "no duplicates, no stale servers" % (LEASE_S + 4, time.monotonic() - t0,
                                                     len(r["instances"])))

        # fault 3: sim-a restarted: its new instances appear
        procs["a"] = server("a", 1)
        await poll(c, "list_instances", lambda r: any(server_of(i["id"]) == 1 for i in r["instances"]),
                   "the restarted sim-a's instances", 40)
        print("multihost: sim-a restarted: its new instances listed")

        # the same latency on one host: a fieldsimd with its own gateway
        one = Proc(lan, "gw", [a.fieldsimd, "--port", "0", "--no-dds", "--workers", "1"], env)
        others.append(one)
        p1 = int(one.wait_line(r"gateway http://127\.0\.0\.1:(\d+)/").group(1))

        class H1:
            scheme = "ws"
            url = "ws://127.0.0.1:%d/" % p1
        c1 = await Client.connect(H1)
        iid = (await c1.ok("create", model="forwarder", params={"control": "joystick"},
                           options={"publish_hz": 1000}))["instance"]
        await c1.ok("subscribe", instance=iid, rate=1000, fields=["q"])
        await c1.ok("take_control", instance=iid)
        local = await latency(c1, iid)
        await c1.close()
        print("multihost: FIGURE command-to-state latency (WebSocket, 1 kHz publish, 60 commands, "
              "machine loaded): "
              "through the gateway to a remote host median %.2f ms p95 %.2f ms; "
              "one host (in-process gateway) median %.2f ms p95 %.2f ms"
              % (remote + local))
        await c.close()
    finally:
        for p in others + [gw] + list(procs.values()):
            p.stop()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--controller", required=True)
    ap.add_argument("--src", required=True)
    ap.add_argument("--inner", action="store_true")
    ap.add_argument("--lan")
    ap.add_argument("--domain", type=int)
    ap.add_argument("--version", required=True)
    a = ap.parse_args()
    if a.inner:
        asyncio.run(drive(a))
        return 0
    if os.geteuid() != 0:
        print("test_multihost: SKIPPED: network namespaces need root")
        return 77
    lan = Lan()
    try:
        lan.up()
        # the client side runs inside the gateway host's namespace
        r = subprocess.run(["ip", "netns", "exec", lan.ns["gw"], sys.executable, __file__, "--inner",
                            "--fieldsimd", a.fieldsimd, "--controller", a.controller, "--src", a.src,
                            "--lan", json.dumps(lan.__dict__), "--version", a.version,
                            "--domain", str(1 + os.getpid() % 200)], timeout=400)
        if r.returncode == 0:  # the servers' logs stay only when something failed
            import glob
            for f in glob.glob("/tmp/%s-*.log" % lan.tag):
                os.remove(f)
        else:
            print("test_multihost: server logs in /tmp/%s-*.log" % lan.tag)
        return r.returncode
    finally:
        lan.down()
        left = [n for n in sh("ip", "netns", "list").stdout.split() if n.startswith(lan.tag + "-")]
        assert not left, "namespaces left behind: %s" % left


if __name__ == "__main__":
    sys.exit(main())
