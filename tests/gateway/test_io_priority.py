#!/usr/bin/env python3
"""fieldsimd --io-rt-priority (gateway.rt_priority, dds.rt_priority): the
threads that carry operators' commands and states — the gateway's service
thread and the DDS adapter's publisher thread — run SCHED_FIFO at the given
priority, the workers at their own --rt-priority, everything else at normal
scheduling; by default nothing is real-time. Read back from the kernel
(/proc/PID/task/TID/stat: rt_priority and policy) by thread name.
The configuration checks run anywhere; the scheduling checks need
CAP_SYS_NICE (root here) and are skipped, with the reason, without it.
Loopback only, a private DDS domain, a free port.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from fs_domain import private_domain  # noqa: E402

FIELDSIMD = None
SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
SCHED_OTHER, SCHED_FIFO = 0, 1


def run(*args):
    return subprocess.run([FIELDSIMD, *args], capture_output=True, text=True, timeout=30)


def can_be_realtime():
    """Whether this process may use SCHED_FIFO (tried on a short-lived child)."""
    r = subprocess.run([sys.executable, "-c",
                        "import os; os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))"],
                       capture_output=True)
    return r.returncode == 0


def threads_by_name(pid):
    """{name: [(policy, rt_priority), ...]} of every thread of pid."""
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/comm") as f:
                name = f.read().strip()
            with open(f"/proc/{pid}/task/{tid}/stat") as f:
                stat = f.read()
        except FileNotFoundError:
            continue
        # fields after the ")" that ends the name: state is field 3, so
        # rt_priority (40) and policy (41) are at 37 and 38 of the rest
        rest = stat[stat.rindex(")") + 2:].split()
        out.setdefault(name, []).append((int(rest[38]), int(rest[37])))
    return out


class Config(unittest.TestCase):
    def test_flag_sets_both_threads_in_the_effective_config(self):
        r = run("--no-boot", "--port", "0", "--io-rt-priority", "7", "--print-config")
        self.assertEqual(r.returncode, 0, r.stderr)
        eff = json.loads(r.stdout)
        self.assertEqual(eff["gateway"]["rt_priority"], 7)
        self.assertEqual(eff["dds"]["rt_priority"], 7)

    def test_default_is_normal_scheduling(self):
        r = run("--no-boot", "--port", "0", "--print-config")
        self.assertEqual(r.returncode, 0, r.stderr)
        eff = json.loads(r.stdout)
        self.assertEqual(eff["dds"]["rt_priority"], 0)
        self.assertEqual(eff["gateway"].get("rt_priority", 0), 0)

    def test_out_of_range_is_refused(self):
        self.assertEqual(run("--io-rt-priority", "100", "--print-config").returncode, 2)
        with tempfile.TemporaryDirectory() as d:
            for cfg in ({"gateway": {"port": 0, "rt_priority": 100}},
                        {"gateway": {"port": 0, "rt_priority": 2.5}},
                        {"dds": {"rt_priority": 100}}):
                path = os.path.join(d, "c.json")
                with open(path, "w") as f:
                    json.dump(cfg, f)
                r = run("--config", path, "--no-dds", "--domain", "1")
                self.assertNotEqual(r.returncode, 0, cfg)
                self.assertIn("rt_priority", r.stderr, cfg)


class Scheduling(unittest.TestCase):
    def start(self, *extra):
        env = dict(os.environ)
        env["CYCLONEDDS_URI"] = "file://" + os.path.abspath(
            os.path.join(SRC, "config", "cyclonedds.xml"))
        dom = str(private_domain())
        p = subprocess.Popen([FIELDSIMD, "--no-boot", "--port", "0", "--bind", "127.0.0.1",
                              "--domain", dom, "--workers", "2", *extra],
                             env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                             stderr=subprocess.PIPE, text=True)
        self.addCleanup(self.stop, p)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            line = p.stderr.readline()
            if not line:
                break
            if "gateway: station at" in line:
                return p
        self.fail("fieldsimd did not start its gateway")

    @staticmethod
    def stop(p):
        p.terminate()
        try:
            p.wait(10)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
        p.stderr.close()

    def setUp(self):
        if not can_be_realtime():
            print("test_io_priority: SKIPPED the scheduling checks: SCHED_FIFO not "
                  "permitted here (needs CAP_SYS_NICE)", file=sys.stderr)
            self.skipTest("SCHED_FIFO not permitted (needs CAP_SYS_NICE)")

    def test_io_threads_above_the_workers(self):
        p = self.start("--rt-priority", "5", "--io-rt-priority", "7")
        t = threads_by_name(p.pid)
        self.assertEqual(t["fs-gateway"], [(SCHED_FIFO, 7)])
        self.assertEqual(t["fs-dds-publish"], [(SCHED_FIFO, 7)])
        # the two workers (unnamed: "fieldsimd" like the main thread)
        self.assertEqual(sorted(t["fieldsimd"]).count((SCHED_FIFO, 5)), 2)
        # threads that carry no operator traffic stay at normal scheduling
        self.assertEqual(t["fs-gw-requests"], [(SCHED_OTHER, 0)])
        self.assertEqual(t["fs-dds-service"], [(SCHED_OTHER, 0)])

    def test_default_nothing_is_realtime(self):
        p = self.start()
        for name, pols in threads_by_name(p.pid).items():
            for pol in pols:
                self.assertEqual(pol, (SCHED_OTHER, 0), name)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    args, rest = ap.parse_known_args()
    FIELDSIMD = args.fieldsimd
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
