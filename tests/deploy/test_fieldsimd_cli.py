#!/usr/bin/env python3
"""fieldsimd's Unix conventions: --help on stdout with status 0, --version
from the CMake project version (given to this test by CMake, not read from
the binary), getopt_long's two spellings, status 2 for a bad option,
--print-config printing the effective configuration with secrets masked,
and SIGHUP reloading tokens and the TLS certificate without dropping a
connected session. Loopback only; no DDS.
"""
import argparse
import json
import os
import re
import signal
import ssl
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "gateway"))
from gwclient import Client  # noqa: E402

FIELDSIMD = None
VERSION = None
TOKEN_A = "a3f1c2d4e5b60718293a4b5c6d7e8f90"
TOKEN_B = "0f9e8d7c6b5a49382716a5b4c3d2e1f0"


def run(*args):
    return subprocess.run([FIELDSIMD] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, timeout=30)


class Conventions(unittest.TestCase):
    def test_help_version_and_bad_options(self):
        r = run("--help")
        self.assertEqual(r.returncode, 0)
        self.assertTrue(r.stdout.startswith("usage: fieldsimd"), r.stdout[:80])
        self.assertEqual(r.stderr, "")
        self.assertIn("Exit status", r.stdout)
        r = run("--version")
        self.assertEqual((r.returncode, r.stdout), (0, "fieldsimd (fieldsim) %s\n" % VERSION))
        for bad in (["--bogus"], ["--port"], ["--port", "x"], ["--domain=999"], ["extra"],
                    ["--gateway-only", "--no-gateway"]):
            r = run(*bad)
            self.assertEqual(r.returncode, 2, bad)
            self.assertEqual(r.stdout, "", bad)
            self.assertTrue(r.stderr.startswith("fieldsimd: "), (bad, r.stderr))

    def test_print_config_is_effective_and_masked(self):
        with tempfile.TemporaryDirectory() as d:
            cfg = os.path.join(d, "c.json")
            json.dump({"server": {"id": 5}, "dds": {"domain": 3},
                       "gateway": {"port": 8080, "tokens": [
                           {"token": TOKEN_A, "role": "admin", "name": "ops"}]}}, open(cfg, "w"))
            # both getopt_long spellings: --opt=value and --opt value
            r = run("--config", cfg, "--port=1234", "--domain", "7", "--workers=2", "--print-config")
            self.assertEqual(r.returncode, 0, r.stderr)
            eff = json.loads(r.stdout)
            self.assertEqual(eff["gateway"]["port"], 1234)
            self.assertEqual(eff["dds"]["domain"], 7)
            self.assertEqual(eff["server"]["id"], 5)
            self.assertEqual(eff["server"]["workers"], 2)
            self.assertFalse(eff["server"]["pin_workers"])
            self.assertEqual(eff["gateway"]["tokens"][0]["token"], "***")
            self.assertEqual(eff["gateway"]["tokens"][0]["name"], "ops")
            self.assertNotIn(TOKEN_A, r.stdout)
            r = run("--config", cfg, "--no-gateway", "--no-dds", "--print-config")
            eff = json.loads(r.stdout)
            self.assertNotIn("gateway", eff)
            self.assertFalse(eff["dds"]["enabled"])
            # worker pinning: the flag, or the config key (which must be a boolean)
            r = run("--config", cfg, "--pin-workers", "--print-config")
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(json.loads(r.stdout)["server"]["pin_workers"])
            json.dump({"server": {"pin_workers": True}}, open(cfg, "w"))
            r = run("--config", cfg, "--print-config")
            self.assertTrue(json.loads(r.stdout)["server"]["pin_workers"])
            json.dump({"server": {"pin_workers": 1}}, open(cfg, "w"))
            r = run("--config", cfg, "--print-config")
            self.assertEqual(r.returncode, 2, r.stdout)
            self.assertIn("pin_workers", r.stderr)


def self_signed(d, name):
    cert, key = os.path.join(d, name + ".pem"), os.path.join(d, name + ".key")
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "2",
                    "-subj", "/CN=" + name, "-keyout", key, "-out", cert],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return cert, key


class Reload(unittest.IsolatedAsyncioTestCase):
    async def asyncSetUp(self):
        self.dir = tempfile.TemporaryDirectory()
        d = self.dir.name
        self.tokens = os.path.join(d, "tokens.json")
        self.write_tokens(TOKEN_A)
        c1, k1 = self_signed(d, "one")
        self.cert, self.key = os.path.join(d, "server.pem"), os.path.join(d, "server.key")
        os.replace(c1, self.cert)
        os.replace(k1, self.key)
        cfg = os.path.join(d, "fieldsimd.json")
        json.dump({"instances": [], "gateway": {
            "port": 0, "tokens_file": self.tokens, "session_grace_s": 120,
            "tls": {"cert": self.cert, "key": self.key}}}, open(cfg, "w"))
        self.log = open(os.path.join(d, "server.log"), "w+")
        self.p = subprocess.Popen([FIELDSIMD, "--config", cfg, "--no-dds", "--workers", "1"],
                                  stdout=subprocess.DEVNULL, stderr=self.log)
        m = self.wait_log(r"gateway https?://127\.0\.0\.1:(\d+)/|gateway.*:(\d+)/")
        port = int(m.group(1) or m.group(2))

        class H:
            scheme = "wss"
            url = "wss://127.0.0.1:%d/" % port
        self.host, self.port = H, port

    async def asyncTearDown(self):
        self.p.send_signal(signal.SIGTERM)
        self.p.wait(timeout=20)
        self.dir.cleanup()

    def write_tokens(self, *tokens):
        tmp = self.tokens + ".tmp"
        json.dump([{"token": t, "role": "operator", "name": "station%d" % i}
                   for i, t in enumerate(tokens)], open(tmp, "w"))
        os.replace(tmp, self.tokens)

    def reload(self, n_tokens):
        """SIGHUP and wait for the reload line that follows it."""
        self.log.flush()
        after = self.log.seek(0, os.SEEK_END)
        self.p.send_signal(signal.SIGHUP)
        m = self.wait_log(r"gateway: reloaded: (\d+) token\(s\)", after=after)
        self.assertEqual(m.group(1), str(n_tokens))

    def wait_log(self, pattern, timeout=20, after=0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.log.flush()
            self.log.seek(after)
            m = re.search(pattern, self.log.read())
            if m:
                return m
            self.assertIsNone(self.p.poll(), "fieldsimd exited")
            time.sleep(0.05)
        self.log.seek(0)
        self.fail("no %r in:\n%s" % (pattern, self.log.read()))

    def served_cert(self):
        pem = ssl.get_server_certificate(("127.0.0.1", self.port))
        return ssl.PEM_cert_to_DER_cert(pem)

    async def test_sighup_reloads_tokens_and_certificate_keeping_sessions(self):
        file_der = lambda p: ssl.PEM_cert_to_DER_cert(open(p).read())
        self.assertEqual(self.served_cert(), file_der(self.cert))
        kept = await Client.connect(self.host, token=TOKEN_A)
        self.assertEqual(kept.hello["type"], "reply", kept.hello)
        self.assertEqual(kept.hello["role"], "operator")
        # new tokens and a new certificate at the same paths, then SIGHUP
        self.write_tokens(TOKEN_B)
        c2, k2 = self_signed(self.dir.name, "two")
        os.replace(c2, self.cert)
        os.replace(k2, self.key)
        self.p.send_signal(signal.SIGHUP)
        m = self.wait_log(r"gateway: reloaded: (\d+) token\(s\); TLS certificate (\S+)")
        self.assertEqual(m.group(1), "1")
        self.assertEqual(m.group(2), "re-read")
        # the connected session is still there and answers
        r = await kept.req("ping", t=1.0)
        self.assertEqual(r["type"], "reply", r)
        # the old token is refused, the new one accepted, the new cert served
        old = await Client.connect(self.host, token=TOKEN_A)
        self.assertEqual(old.hello["type"], "error", old.hello)
        await old.close()
        new = await Client.connect(self.host, token=TOKEN_B)
        self.assertEqual(new.hello["type"], "reply", new.hello)
        await new.close()
        self.assertEqual(self.served_cert(), file_der(self.cert))
        self.assertIsNone(self.p.poll())
        await kept.close()

    async def test_reload_that_reorders_tokens_keeps_each_session_with_its_own_token(self):
        # Sessions are keyed by their token, not by its place in the table:
        # after a reload that swaps A and B, a session opened with B must
        # resume with B and only with B (an index would now name A).
        self.write_tokens(TOKEN_A, TOKEN_B)
        self.reload(2)
        b = await Client.connect(self.host, token=TOKEN_B)
        self.assertEqual(b.hello["type"], "reply", b.hello)
        sid = b.session
        await b.close()  # detached: within its grace period it may resume
        self.write_tokens(TOKEN_B, TOKEN_A)
        self.reload(2)
        other = await Client.connect(self.host, token=TOKEN_A, session=sid)
        self.assertEqual(other.hello["type"], "reply", other.hello)
        self.assertFalse(other.hello["resumed"], "B's session resumed with token A")
        self.assertNotEqual(other.session, sid)
        await other.close()
        own = await Client.connect(self.host, token=TOKEN_B, session=sid)
        self.assertEqual(own.hello["type"], "reply", own.hello)
        self.assertTrue(own.hello["resumed"], "B's session did not resume with B")
        self.assertEqual(own.session, sid)
        await own.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--version", required=True)
    a, rest = ap.parse_known_args()
    FIELDSIMD, VERSION = a.fieldsimd, a.version
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
