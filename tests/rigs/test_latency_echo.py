#!/usr/bin/env python3
"""fieldsim-latency --echo, the floor measured the same way: the rig's
controllers, schedule, event loop and command frames against a plain
libwebsockets echo server (tests/gateway/lws_echo.c) instead of the
gateway. Every command must come back as its own echo (the rig's table and
sample file count each one once, none lost), and --echo must refuse what
an echo server cannot do (spawning fieldsimd, DDS, --load, --hops).
Figures are not judged. Loopback only; the echo server picks a free port.

usage: test_latency_echo.py FIELDSIM_LATENCY LWS_ECHO
"""
import csv
import os
import subprocess
import sys
import tempfile

CLIENTS = [1, 3]
COMMANDS = 20


def main():
    rig, echo_bin = sys.argv[1], sys.argv[2]
    echo = subprocess.Popen([echo_bin], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    try:
        line = echo.stdout.readline()
        assert line.startswith("PORT "), f"lws_echo said {line!r}"
        port = line.split()[1]
        with tempfile.TemporaryDirectory(prefix="latency-echo.") as d:
            samples = os.path.join(d, "samples.csv")
            out = subprocess.run(
                [rig, "--echo", "--port", port, "--clients", ",".join(map(str, CLIENTS)),
                 "--commands", str(COMMANDS), "--samples", samples,
                 # a loaded host can take over a second for a frame: not a loss here
                 "--timeout", "10"],
                capture_output=True, text=True, timeout=300)
            sys.stdout.write(out.stdout)
            sys.stderr.write(out.stderr)
            assert out.returncode == 0, f"rig exit {out.returncode}"
            rows = [ln.split() for ln in out.stdout.splitlines()
                    if ln.split() and ln.split()[0].isdigit()]
            assert [(int(r[0]), int(r[1]), int(r[2])) for r in rows] == \
                [(n, n * COMMANDS, 0) for n in CLIENTS], rows
            with open(samples) as f:
                got = list(csv.DictReader(f))
            for n in CLIENTS:
                mine = [r for r in got if r["clients"] == str(n)]
                assert len(mine) == n * COMMANDS, (n, len(mine))
                assert all(r["transport"] == "ws-echo" and float(r["latency_us"]) > 0
                           for r in mine), mine[:3]
        for bad in (["--spawn", "/bin/true"], ["--dds"], ["--load", "2"], ["--hops", "x.csv"],
                    ["--thread-per-client"]):
            r = subprocess.run([rig, "--echo", "--port", port, *bad], capture_output=True,
                               text=True, timeout=30)
            assert r.returncode == 2, (bad, r.returncode, r.stderr)
    finally:
        echo.stdin.close()
        echo.wait(timeout=30)
    print("test_latency_echo: OK")


if __name__ == "__main__":
    main()
