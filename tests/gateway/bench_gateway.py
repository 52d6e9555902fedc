#!/usr/bin/env python3
"""WebSocket figures for docs/benchmarks.md: command-to-state latency with
1/10/100 clients at 50 Hz subscriptions beside a plain libwebsockets echo
round trip, and fan-out at 30 Hz with the gateway host's CPU. Prints; asserts
nothing.

  bench_gateway.py --bin build/<dir>/tests/gateway [--clients 1 10 100]
                   [--subscribers 100 1000]
"""
import argparse
import os
import subprocess
import sys
import time


def start(cmd):
    p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL)
    line = p.stdout.readline().decode()
    return p, int(line.split()[1])


def cpu_s(pid):
    with open("/proc/%d/stat" % pid) as f:
        parts = f.read().rsplit(")", 1)[1].split()
    return (int(parts[11]) + int(parts[12])) / os.sysconf("SC_CLK_TCK")


def stop(p):
    p.stdin.close()
    p.wait(timeout=30)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--clients", type=int, nargs="*", default=[1, 10, 100])
    ap.add_argument("--subscribers", type=int, nargs="*", default=[100, 1000])
    ap.add_argument("--commands", type=int, default=500)
    a = ap.parse_args()
    b = lambda n: os.path.join(a.bin, n)
    with open("/proc/cpuinfo") as f:
        model = next((l.split(":", 1)[1].strip() for l in f if l.startswith("model name")), "?")
    print("machine: %s, %d cores, load average %.2f" % (model, os.cpu_count(), os.getloadavg()[0]))
    echo, eport = start([b("lws_echo")])
    print(subprocess.run([b("gw_bench"), "--port", str(eport), "echo", "--commands",
                          str(a.commands)], capture_output=True, text=True).stdout.strip())
    stop(echo)
    # Many clients of one (loopback, token-less) origin: raise the per-token
    # session bound and the pre-hello socket cap along with max_clients
    # (their defaults, 32 and 64, turned 100 clients away: no samples).
    cfg = ('{"port": 0, "limits": {"max_clients": 4096, "max_sessions_per_token": 4096, '
           '"max_unauthenticated": 4096}}')
    for n in a.clients:
        host, port = start([b("gw_test_host"), "--config", cfg, "--timeout", "300"])
        print(subprocess.run([b("gw_bench"), "--port", str(port), "latency", "--clients", str(n),
                              "--commands", str(a.commands), "--sub-hz", "50"],
                             capture_output=True, text=True).stdout.strip())
        stop(host)
    for n in a.subscribers:
        host, port = start([b("gw_test_host"), "--config", cfg, "--timeout", "300"])
        bench = subprocess.Popen([b("gw_bench"), "--port", str(port), "fanout", "--clients",
                                  str(n), "--sub-hz", "30", "--seconds", "6"],
                                 stdout=subprocess.PIPE, text=True)
        time.sleep(2.5)  # connect, subscribe, settle
        c0, k0, t0 = cpu_s(host.pid), cpu_s(bench.pid), time.monotonic()
        time.sleep(4.0)
        c1, k1, t1 = cpu_s(host.pid), cpu_s(bench.pid), time.monotonic()
        out = bench.communicate(timeout=120)[0].strip()
        print("%s; host (engine + gateway) CPU %.0f %% of one core, client %.0f %%" %
              (out, 100 * (c1 - c0) / (t1 - t0), 100 * (k1 - k0) / (t1 - t0)))
        stop(host)


if __name__ == "__main__":
    sys.exit(main())
