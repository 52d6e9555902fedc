#!/usr/bin/env python3
"""fieldsim-ctl record start|stop over DDS against a real fieldsimd (no
gateway; a private domain, loopback): the server records the instance into
its recording directory, the reply names the file, and
`fieldsim-model replay --check` (the recording's own reader and a
re-simulation) reproduces every recorded state bit for bit. Stopping an
instance that is not recorded is refused (status 1)."""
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

A = None


def ctl(*args):
    r = subprocess.run([A.ctl, "--domain", A.domain] + list(args), capture_output=True, text=True,
                       timeout=60)
    return r.returncode, r.stdout, r.stderr


class CtlRecord(unittest.TestCase):
    def test_record_over_dds(self):
        with tempfile.TemporaryDirectory() as tmp:
            cfg = os.path.join(tmp, "c.json")
            json.dump({"record": {"dir": tmp}, "instances": [{"machine": "shovel"}]}, open(cfg, "w"))
            srv = subprocess.Popen([A.fieldsimd, "--config", cfg, "--domain", A.domain,
                                    "--no-gateway", "--workers", "1"],
                                   stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                   stderr=subprocess.PIPE, text=True)
            try:
                inst = None
                for _ in range(100):
                    rc, out, _ = ctl("list")
                    rows = [l.split() for l in out.splitlines()[1:] if l.strip()]
                    if rc == 0 and rows:
                        inst = rows[0][0]
                        break
                    time.sleep(0.1)
                self.assertIsNotNone(inst, "no instance listed")
                rc, out, err = ctl("record", "start", inst, "--name=dds.mcap", "--state-hz", "20")
                self.assertEqual(rc, 0, err)
                start = json.loads(out)
                self.assertEqual(start["path"], os.path.join(tmp, "dds.mcap"))
                time.sleep(1.0)
                rc, out, err = ctl("record", "stop", inst)
                self.assertEqual(rc, 0, err)
                stop = json.loads(out)
                self.assertEqual((stop["recording"], stop["path"], stop["error"]),
                                 (start["recording"], start["path"], ""))
                self.assertGreater(stop["messages"], 10)
                rc, out, err = ctl("record", "stop", inst)
                self.assertEqual(rc, 1, out + err)
                self.assertIn("not being recorded", err)
            finally:
                srv.terminate()
                srv.wait(timeout=30)
            r = subprocess.run([A.model, "replay", os.path.join(tmp, "dds.mcap"), "--check"],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("bit-identical", r.stdout)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--ctl", required=True)
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--model", required=True)
    A, rest = ap.parse_known_args()
    A.domain = str(private_domain())
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
