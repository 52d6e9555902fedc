#!/usr/bin/env python3
"""WebSocket benchmarks of the gateway (prints figures; asserts nothing).

  bench_ws.py --host build/.../gw_test_host latency [--clients 1 10 100]
  bench_ws.py --host ... fanout --subscribers 1000 --rate 30

latency: one operator commands a testcart publishing every step (1 kHz);
N-1 more clients subscribe to it at 50 Hz; the operator subscribes to every
publication so it sees the first state that applied each command. Latency = first state with seq >= s arriving - command s sent, on
the client's clock. Floor: the `ping` op round trip on the same connection.
The client is Python asyncio (websockets), which adds its own cost.
fanout: S subscribers at R Hz each on one instance; the gateway's CPU share
(utime+stime from /proc) and the delivered rate.
"""
import argparse
import asyncio
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gwclient import Client, Host  # noqa: E402


def pct(xs, p):
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(p / 100 * len(xs)))]


def cpu_s(pid):
    with open("/proc/%d/stat" % pid) as f:
        parts = f.read().rsplit(")", 1)[1].split()
    return (int(parts[11]) + int(parts[12])) / os.sysconf("SC_CLK_TCK")


async def latency(host, n_clients, n_cmds=300):
    op = await Client.connect(host)
    iid = (await op.ok("create", model="testcart", options={"publish_hz": 0}))["instance"]
    await op.ok("take_control", instance=iid)
    await op.ok("subscribe", instance=iid, rate=0, fields=["x"])
    others = [await Client.connect(host) for _ in range(n_clients - 1)]
    for c in others:
        await c.ok("subscribe", instance=iid, rate=50, fields=["x"])
    lat, floor = [], []
    for s in range(1, n_cmds + 1):
        t0 = time.perf_counter()
        await op.ws.send(json.dumps({"op": "command", "instance": iid, "seq": s,
                                     "fields": {"force": 1.0 if s % 2 else -1.0}}))
        while not (op.states and op.states[-1]["seq"] >= s):
            op.new_state.clear()
            await asyncio.wait_for(op.new_state.wait(), 5)
        lat.append(time.perf_counter() - t0)
        op.states.clear()
        t0 = time.perf_counter()
        await op.ok("ping")
        floor.append(time.perf_counter() - t0)
        await asyncio.sleep(0.02)  # 50 Hz commands
    for c in others:
        await c.close()
    await op.ok("destroy", instance=iid)
    await op.close()
    ms = lambda xs, p: 1e3 * pct(xs, p)
    print("clients %4d  cmd->state p50 %.2f ms p99 %.2f ms max %.2f ms | ping floor p50 %.2f ms p99 %.2f ms"
          % (n_clients, ms(lat, 50), ms(lat, 99), 1e3 * max(lat), ms(floor, 50), ms(floor, 99)))


async def fanout(host, n_subs, rate, seconds=5.0):
    admin = await Client.connect(host)
    iid = (await admin.ok("create", model="testcart", options={"publish_hz": 100}))["instance"]
    subs = []
    for _ in range(n_subs):
        c = await Client.connect(host)
        await c.ok("subscribe", instance=iid, rate=rate)
        subs.append(c)
    await asyncio.sleep(1.0)
    n0 = sum(len(c.states) for c in subs)
    c0, t0 = cpu_s(host.proc.pid), time.monotonic()
    await asyncio.sleep(seconds)
    n1 = sum(len(c.states) for c in subs)
    c1, t1 = cpu_s(host.proc.pid), time.monotonic()
    per = (n1 - n0) / (t1 - t0) / n_subs
    print("subscribers %5d at %g Hz: delivered %.1f Hz each (%.0f msg/s), host CPU %.0f %% of one core"
          " (engine + gateway)" % (n_subs, rate, per, per * n_subs, 100 * (c1 - c0) / (t1 - t0)))
    for c in subs:
        await c.close()
    await admin.close()


async def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", required=True)
    ap.add_argument("what", choices=["latency", "fanout"])
    ap.add_argument("--clients", type=int, nargs="*", default=[1, 10, 100])
    ap.add_argument("--subscribers", type=int, nargs="*", default=[100, 1000])
    ap.add_argument("--rate", type=float, default=30)
    a = ap.parse_args()
    host = Host(a.host, {"limits": {"max_clients": 4096}}, timeout=600)
    try:
        if a.what == "latency":
            for n in a.clients:
                await latency(host, n)
        else:
            for n in a.subscribers:
                await fanout(host, n, a.rate)
    finally:
        host.close()


asyncio.run(main())
