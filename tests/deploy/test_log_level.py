#!/usr/bin/env python3
"""fieldsimd --log-level error|warn|info|debug reaches Cyclone DDS: what
Cyclone writes on stderr at each level, started for real with a DDS domain.

Cyclone's messages are provoked through its configuration (CYCLONEDDS_URI),
so each one's category is known from Cyclone's own source, not from
fieldsimd:
  - error:   a configuration file that does not exist ("can't open
             configuration file", DDS_LC_ERROR; the server then fails);
  - warning: a duration without its unit ("use of default unit is
             deprecated", DDS_LC_WARNING);
  - info:    an interface left to Cyclone to choose ("determined lo ... as
             highest quality interface", DDS_LC_INFO) — only in a network
             namespace this test creates, where lo is the only interface (as
             root; skipped, and said so, otherwise: in the machine's own
             namespace Cyclone would choose a non-loopback interface);
  - trace:   the configuration dump ("config: Domain/General/...",
             DDS_LC_CONFIG) and discovery ("SPDP"), Cyclone's tracing.
Each level shows its own category and the ones above it, never the ones
below. Loopback only; a private domain id.
"""
import argparse
import os
import re
import signal
import subprocess
import sys
import time
import unittest
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
from fs_domain import private_domain  # noqa: E402

FIELDSIMD = SRC = None
LEVELS = ["error", "warn", "info", "debug"]
# The categories each level shows (hand-written from docs/deploy.md).
SHOWS = {"error": {"error"}, "warn": {"error", "warning"},
         "info": {"error", "warning", "info"},
         "debug": {"error", "warning", "info", "trace"}}
PATTERNS = {"error": r"can't open configuration file",
            "warning": r"use of default unit is deprecated",
            "info": r"determined lo \(udp/127\.0\.0\.1\) as highest quality interface",
            "trace": r"config: Domain/General/|SPDP"}
DOMAIN = str(private_domain())
UNITLESS = "<Discovery><LeaseDuration>10</LeaseDuration></Discovery>"


def run_fieldsimd(level, uri, prefix=(), seconds=2.0):
    """Start fieldsimd with CYCLONEDDS_URI=uri, let it run `seconds`, stop it
    with SIGTERM; return (status, stderr)."""
    env = dict(os.environ, CYCLONEDDS_URI=uri)
    p = subprocess.Popen(list(prefix) + [FIELDSIMD, "--domain", DOMAIN, "--no-gateway", "--no-boot",
                                         "--workers", "1", "--log-level", level],
                         env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.1)
    if p.poll() is None:
        p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=30)
    return p.returncode, err


def shown(err):
    return {cat for cat, pat in PATTERNS.items() if re.search(pat, err)}


class LogLevel(unittest.TestCase):
    shipped = None

    @classmethod
    def setUpClass(cls):
        cls.shipped = "file://" + os.path.join(SRC, "config", "cyclonedds.xml")

    def test_error_reaches_every_level(self):
        for level in LEVELS:
            rc, err = run_fieldsimd(level, "file:///nonexistent/fieldsim-cyclonedds.xml")
            self.assertEqual(rc, 1, (level, err))
            self.assertIn("error", shown(err), (level, err))

    def test_warning_and_trace_by_level(self):
        for level in LEVELS:
            rc, err = run_fieldsimd(level, self.shipped + "," + UNITLESS)
            self.assertEqual(rc, 0, (level, err))
            got = shown(err) - {"info"}  # info: the namespace test below
            want = SHOWS[level] - {"error", "info"}
            self.assertEqual(got, want, "level %s wrote:\n%s" % (level, err[:2000]))

    @unittest.skipUnless(os.geteuid() == 0, "not root: no network namespace for the "
                         "info-category check (Cyclone's interface choice)")
    def test_info_by_level_in_a_loopback_only_namespace(self):
        ns = "fs-loglevel-%d" % os.getpid()
        subprocess.run(["ip", "netns", "add", ns], check=True)
        try:
            subprocess.run(["ip", "-n", ns, "link", "set", "lo", "up"], check=True)
            uri = ("<General><Interfaces><NetworkInterface autodetermine=\"true\"/></Interfaces>"
                   "<AllowMulticast>false</AllowMulticast></General>" + UNITLESS)
            for level in LEVELS:
                rc, err = run_fieldsimd(level, uri, prefix=["ip", "netns", "exec", ns])
                self.assertEqual(rc, 0, (level, err))
                got = shown(err)
                self.assertEqual(got, SHOWS[level] - {"error"},
                                 "level %s wrote:\n%s" % (level, err[:2000]))
        finally:
            subprocess.run(["ip", "netns", "del", ns], check=False)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--src", required=True)
    a, rest = ap.parse_known_args()
    FIELDSIMD, SRC = a.fieldsimd, a.src
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
