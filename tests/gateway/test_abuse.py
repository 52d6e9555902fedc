#!/usr/bin/env python3
"""Abuse tests of the fieldsim.v1 gateway: what a hostile web page, a curious
trainee or a broken client can try, against tests/gateway/gw_test_host on a
free loopback port. Python's websockets (not our code) is the well-behaved
client; raw sockets make the odd upgrades and the clients that never read.

Each test states the rule it checks (docs/protocol.md, "Security and
limits"); expectations are counts and bounds from the configuration the test
itself gives, never recorded output, and nothing is timed except generous
deadlines for something to happen at all.
"""
import argparse
import asyncio
import base64
import json
import os
import socket
import subprocess
import sys
import tempfile
import time
import unittest

from gwclient import Client, Host, RawClient

HOST_BIN = None

# Tokens long enough for any bind (min_token_length 16), made up here.
OBS = "obs-5b0e7c1d9a2f4e63"
OPR = "opr-8c2d4f6a1b3e5d70"
ADM = "adm-1f3e5d7c9b2a4c68"
TOKENS = [{"token": OBS, "role": "observer", "name": "wall"},
          {"token": OPR, "role": "operator", "name": "station"},
          {"token": ADM, "role": "admin", "name": "instructor"}]


def upgrade(port, headers=(), timeout=5.0):
    """A hand-made WebSocket upgrade with the given extra header lines;
    returns (HTTP status, socket). The caller closes the socket."""
    s = socket.create_connection(("127.0.0.1", port), timeout=timeout)
    key = base64.b64encode(os.urandom(16)).decode()
    req = ("GET / HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\n"
           "Connection: Upgrade\r\nSec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n"
           "Sec-WebSocket-Protocol: fieldsim.v1\r\n" % (port, key))
    for h in headers:
        req += h + "\r\n"
    s.sendall((req + "\r\n").encode("latin-1"))
    resp = b""
    try:
        while b"\r\n\r\n" not in resp:
            chunk = s.recv(1)
            if not chunk:
                break
            resp += chunk
    except (socket.timeout, ConnectionResetError):
        pass
    status = int(resp.split(b" ")[1]) if resp.startswith(b"HTTP/") else 0
    return status, s


def upgrade_status(port, headers=()):
    status, s = upgrade(port, headers)
    s.close()
    return status


def frames(data):
    """Text payloads of the unmasked server frames in data (small frames)."""
    out, i = [], 0
    while i + 2 <= len(data):
        op, n = data[i] & 0x0F, data[i + 1] & 0x7F
        i += 2
        if n == 126:
            n = int.from_bytes(data[i:i + 2], "big")
            i += 2
        elif n == 127:
            n = int.from_bytes(data[i:i + 8], "big")
            i += 8
        if i + n > len(data):
            break
        out.append((op, data[i:i + n]))
        i += n
    return out


class Origins(unittest.TestCase):
    """An Origin that is present must be readable and allowed, whatever its
    length or shape; only a request without one (not a browser) is let in
    unchecked."""

    @classmethod
    def setUpClass(cls):
        cls.local = Host(HOST_BIN, {})
        cls.tokens = Host(HOST_BIN, {"tokens": TOKENS})

    @classmethod
    def tearDownClass(cls):
        assert cls.local.close() == 0
        assert cls.tokens.close() == 0

    def test_long_foreign_origins_refused(self):
        p = self.local.port
        for n in (150, 159, 160, 161, 190, 1000, 3000):
            origin = "http://" + "e" * (n - len("http://.example")) + ".example"
            self.assertEqual(len(origin), n)
            self.assertNotEqual(upgrade_status(p, ["Origin: " + origin]), 101,
                                "a %d-byte foreign Origin was let in" % n)

    def test_allowed_origin_with_a_long_tail_refused(self):
        p = self.local.port
        own = "http://127.0.0.1:%d" % p
        self.assertEqual(upgrade_status(p, ["Origin: " + own]), 101)
        for tail in ("/", ".evil.example", "a" * 200, "a" * 2000):
            self.assertNotEqual(upgrade_status(p, ["Origin: " + own + tail]), 101, tail[:20])

    def test_odd_origins_refused(self):
        p = self.local.port
        own = "http://127.0.0.1:%d" % p
        for hdrs in (["Origin: null"], ["Origin: " + own + "\x01"],
                     ["Origin: " + own.upper()], ["Origin: http://127.0.0.1"],
                     ["Origin: " + own, "Origin: http://evil.example"],
                     ["Origin: http://evil.example", "Origin: " + own]):
            self.assertNotEqual(upgrade_status(p, hdrs), 101, repr(hdrs))
        self.assertEqual(upgrade_status(p, []), 101)  # no Origin: not a browser

    def test_own_host_is_the_default_origin_with_tokens(self):
        # With tokens, the gateway's own origin is the name the browser used
        # (Origin == scheme://Host); a page elsewhere is refused.
        p = self.tokens.port
        for host in ("sim.example:%d" % p, "10.1.2.3:%d" % p):
            st, s = upgrade(p, ["Origin: http://" + host])
            s.close()
            self.assertNotEqual(st, 101, "Host 127.0.0.1 but Origin %s" % host)
        self.assertEqual(upgrade_status(p, ["Origin: http://127.0.0.1:%d" % p]), 101)


class Unauthenticated(unittest.IsolatedAsyncioTestCase):
    """Connections that have not said hello cost little and go soon."""

    async def test_idle_sockets_do_not_lock_out_a_real_client(self):
        host = Host(HOST_BIN, {"tokens": TOKENS,
                               "limits": {"max_clients": 4, "max_unauthenticated": 4}})
        idle = []
        try:
            for _ in range(12):  # three times the limit, never a hello
                st, s = upgrade(host.port)
                self.assertEqual(st, 101)
                idle.append(s)
            c = await Client.connect(host, token=OPR)
            self.assertEqual(c.hello["type"], "reply", c.hello)
            await c.ok("ping")
            # Four real clients fill max_clients; the fifth is told so.
            more = [await Client.connect(host, token=OBS) for _ in range(3)]
            for m in more:
                self.assertEqual(m.hello["type"], "reply")
            extra = await Client.connect(host, token=OBS)
            self.assertEqual((extra.hello["type"], extra.hello["code"]), ("error", "limit"))
            await extra.wait_for(lambda: extra.ws.closed, what="close of the extra client")
            self.assertEqual(extra.ws.close_code, 1013)
            for m in [c] + more:
                await m.close()
        finally:
            for s in idle:
                s.close()
            self.assertEqual(host.close(), 0)

    async def test_no_hello_in_time_is_closed(self):
        host = Host(HOST_BIN, {"hello_timeout_s": 1})
        try:
            st, s = upgrade(host.port)
            self.assertEqual(st, 101)
            s.settimeout(15)
            data = b""
            while True:  # until the server closes (long bound: ends at the close)
                chunk = s.recv(4096)
                if not chunk:
                    break
                data += chunk
            codes = [int.from_bytes(p[:2], "big") for op, p in frames(data) if op == 8]
            self.assertEqual(codes, [1008])
            s.close()
            c = await Client.connect(host)  # saying hello at once is fine
            await c.ok("ping")
            await c.close()
        finally:
            self.assertEqual(host.close(), 0)

    async def test_token_guessing_is_closed(self):
        host = Host(HOST_BIN, {"tokens": TOKENS, "limits": {"max_bad_tokens": 3}})
        try:
            c = await Client.connect(host, hello=False)
            for i in range(3):
                r = await c.req("hello", token="guess-%d-0123456789abcdef" % i)
                self.assertEqual((r["type"], r["code"]), ("error", "unauthenticated"))
            await c.wait_for(lambda: c.ws.closed, what="close after three unknown tokens")
            self.assertEqual(c.ws.close_code, 1008)
            ok = await Client.connect(host, token=OBS)  # the gateway is still there
            self.assertEqual(ok.hello["type"], "reply")
            await ok.close()
        finally:
            self.assertEqual(host.close(), 0)

    async def test_sessions_per_token_bounded(self):
        # connect/hello/close inside the grace period: each leaves a session
        host = Host(HOST_BIN, {"tokens": TOKENS, "session_grace_s": 60,
                               "limits": {"max_sessions_per_token": 3}})
        try:
            for _ in range(10):
                c = await Client.connect(host, token=OBS)
                self.assertEqual(c.hello["type"], "reply")
                await c.close()
            await asyncio.sleep(0.2)
            self.assertLessEqual(host.metrics()["fieldsim_gateway_sessions"], 3)
            # three attached sessions: a fourth is refused, another token is not
            held = [await Client.connect(host, token=OBS) for _ in range(3)]
            r = (await Client.connect(host, token=OBS)).hello
            self.assertEqual((r["type"], r["code"]), ("error", "limit"))
            other = await Client.connect(host, token=OPR)
            self.assertEqual(other.hello["type"], "reply")
            for c in held + [other]:
                await c.close()
        finally:
            self.assertEqual(host.close(), 0)


class Queues(unittest.IsolatedAsyncioTestCase):
    async def test_global_queue_cap_with_many_non_reading_clients(self):
        per_client, total = 4 << 20, 4 << 20
        host = Host(HOST_BIN, {"limits": {"send_queue_bytes": per_client,
                                          "send_queue_total_bytes": total,
                                          "rate_per_s": 1e6, "burst": 1e6,
                                          "max_clients": 100}})
        clients = []
        try:
            probe = await Client.connect(host)
            reply_len = len(json.dumps(await probe.ok("list_models")))
            heap0 = host.heap_bytes()
            # 24 clients each asking for about 2 MiB of replies it never reads:
            # below its own bound, 12 times the total one together.
            n_req = (2 << 20) // reply_len

            # The raw clients use blocking sockets: flood from a thread so the
            # event loop keeps answering the server's pings on the probe's
            # connection (a slow flood on a loaded machine or under TSan
            # otherwise starves the probe into a ping timeout).
            def flood():
                for _ in range(24):
                    raw = RawClient(host.port, rcvbuf=4096)
                    clients.append(raw)
                    self.assertEqual(raw.status, 101)
                    raw.send_frame(json.dumps({"op": "hello"}))
                    for i in range(n_req):
                        raw.send_frame(json.dumps({"op": "list_models", "id": i}))

            await asyncio.to_thread(flood)
            peak = 0
            deadline = time.monotonic() + 20
            while time.monotonic() < deadline:
                m = host.metrics()
                peak = max(peak, m["fieldsim_gateway_queued_bytes"])
                if m["fieldsim_gateway_messages_in_total"] >= 24 * (n_req + 1):
                    break
                await asyncio.sleep(0.1)
            for _ in range(5):
                peak = max(peak, host.metrics()["fieldsim_gateway_queued_bytes"])
                await asyncio.sleep(0.1)
            self.assertLessEqual(peak, total + reply_len)
            # The host's live heap, not its RSS (Host.heap_bytes: the
            # allocator moves RSS by itself). Without the cap this is 24 x 2
            # MiB queued; with it, the capped bytes plus what the connections
            # hold besides (their lws buffers, each queued message's node and
            # header: about 40 KiB here, measured), for which 1 MiB is allowed.
            grown = host.heap_bytes() - heap0
            self.assertLess(grown, total + (1 << 20), "the heap grew %d bytes" % grown)
            # Those that read are still served.
            await probe.ok("ping")
            fresh = await Client.connect(host)
            await fresh.ok("list_models")
            await fresh.close()
            await probe.close()
        finally:
            for raw in clients:
                raw.close()
            self.assertEqual(host.close(), 0)


class Answers(unittest.IsolatedAsyncioTestCase):
    """Every request with an id gets exactly one answer."""

    async def collect(self, c, ids, settle=1.0, timeout=10.0):
        """All replies/errors whose id is in ids, until each has one and no
        more arrive for `settle` s."""
        got = {}
        seen = 0
        deadline = time.monotonic() + timeout
        quiet_since = time.monotonic()
        while time.monotonic() < deadline:
            new = c.others[seen:]
            seen = len(c.others)
            for m in new:
                if "id" in m:
                    got.setdefault(json.dumps(m["id"]), []).append(m)
            if new:
                quiet_since = time.monotonic()
            if all(json.dumps(i) in got for i in ids) and \
                    time.monotonic() - quiet_since > settle:
                break
            await asyncio.sleep(0.05)
        return got

    async def test_utf8_cut_in_error_messages_is_answered(self):
        host = Host(HOST_BIN, {"tokens": TOKENS})
        try:
            c = await Client.connect(host, hello=False)
            ids, n = [], 0
            # A multi-byte character at every offset around the 40- and
            # 100-character cuts of the error formats, before and after hello.
            texts = []
            for ch in ("é", "€", "😀"):
                for k in list(range(30, 45)) + list(range(95, 105)) + [150, 158, 159, 160]:
                    texts.append("a" * k + ch + "tail")
            for t in texts:
                n += 1
                ids.append(n)
                await c.send_raw(json.dumps({"op": t, "id": n}))
            await c.send_raw(json.dumps({"op": "hello", "token": ADM, "id": "h"}))
            ids.append("h")
            for t in texts:
                n += 1
                ids.append(n)
                await c.send_raw(json.dumps({"op": "create", "model": t, "id": n}))
                n += 1
                ids.append(n)
                await c.send_raw(json.dumps({"op": "create", "model": "testcart", "id": n,
                                             "options": {t: 1}}))
            got = await self.collect(c, ids)
            missing = [i for i in ids if json.dumps(i) not in got]
            self.assertEqual(missing, [])
            for k, v in got.items():
                self.assertEqual(len(v), 1, "id %s answered %d times" % (k, len(v)))
            await c.close()
        finally:
            self.assertEqual(host.close(), 0)

    async def test_rate_limited_errors_carry_the_id(self):
        # burst 10 at 1/s: 18 at once gives 8 over, below the 10 strikes
        # that close a flooding client
        host = Host(HOST_BIN, {"limits": {"rate_per_s": 1, "burst": 10}})
        try:
            c = await Client.connect(host, hello=False)
            ids = list(range(1, 19))
            for i in ids:
                await c.send_raw(json.dumps({"op": "ping", "id": i}))
            got = await self.collect(c, ids)
            codes = [got[json.dumps(i)][0].get("code") for i in ids if json.dumps(i) in got]
            self.assertEqual(sorted(json.loads(k) for k in got), ids)
            self.assertTrue(all(len(v) == 1 for v in got.values()))
            self.assertIn("rate_limited", codes)
            await c.close()
        finally:
            self.assertEqual(host.close(), 0)

    async def test_every_request_with_an_id_answered_once(self):
        host = Host(HOST_BIN, {"tokens": TOKENS, "limits": {"rate_per_s": 1e5, "burst": 1e5}})
        try:
            c = await Client.connect(host, hello=False)
            rnd = __import__("random").Random(11)
            ops = ["hello", "ping", "list_servers", "list_instances", "list_models", "watch",
                   "create", "destroy", "pause", "resume", "step", "reset", "set_rate",
                   "lock_step", "take_control", "release_control", "command", "subscribe",
                   "unsubscribe", "nonsense"]
            values = [None, 0, -1, 1.5, 1e308, "x", "1", "", [], {}, [1, "a"], {"a": 1},
                      True, "é" * 50, "a" * 200]
            keys = ["instance", "model", "options", "params", "rate", "n", "on", "seq",
                    "fields", "events", "force", "timeout", "token", "session", "t"]
            ids = []
            for n in range(1, 1500):
                # no hello guesses before the real one (three close the connection)
                op = rnd.choice(ops[1:] if n < 700 else ops)
                msg = {"op": op, "id": n if n % 3 else "s%d" % n}
                for _ in range(rnd.randrange(4)):
                    msg[rnd.choice(keys)] = rnd.choice(values)
                if n == 700:
                    msg = {"op": "hello", "token": OPR, "id": n}
                ids.append(msg["id"])
                await c.send_raw(json.dumps(msg))
            got = await self.collect(c, ids, timeout=30)
            missing = [i for i in ids if json.dumps(i) not in got]
            twice = [k for k, v in got.items() if len(v) != 1]
            self.assertEqual((missing, twice), ([], []))
            await c.close()
        finally:
            self.assertEqual(host.close(), 0)


class CreateOptions(unittest.IsolatedAsyncioTestCase):
    """create options meet the rule the config file and DDS apply
    (fs_instance_options_check): the bounds are written out here."""

    async def test_out_of_range_options_refused(self):
        host = Host(HOST_BIN, {})
        try:
            c = await Client.connect(host)
            bad = [{"dt": 1e-300}, {"dt": 0.9e-5}, {"dt": 1.5}, {"dt": -0.001},
                   {"rtf": 1e-320}, {"rtf": 0.0009}, {"rtf": 1001}, {"rtf": -1},
                   {"publish_hz": -3}, {"publish_hz": 1e-300}, {"publish_hz": 10001},
                   {"lockstep_timeout_s": 1e9}, {"lockstep_timeout_s": 1e-9},
                   {"lockstep_timeout_s": -1}]
            for opt in bad:
                r = await c.req("create", model="testcart", options=opt)
                self.assertEqual((r["type"], r.get("code")), ("error", "bad_request"), opt)
            good = [{"dt": 1e-5}, {"dt": 1}, {"rtf": 0}, {"rtf": 0.001}, {"rtf": 1000},
                    {"publish_hz": 0}, {"publish_hz": 0.01}, {"publish_hz": 10000},
                    {"lockstep_timeout_s": 0.001, "lockstep": True, "paused": True}]
            for opt in good:
                iid = (await c.ok("create", model="testcart", options=opt))["instance"]
                await c.ok("destroy", instance=iid)
            self.assertEqual(
                [i for i in (await c.ok("list_instances"))["instances"]], [])
            await c.close()
        finally:
            self.assertEqual(host.close(), 0)


class Subscriptions(unittest.IsolatedAsyncioTestCase):
    async def test_rate_zero_refused_for_observers(self):
        host = Host(HOST_BIN, {"tokens": TOKENS})
        try:
            adm = await Client.connect(host, token=ADM)
            iid = (await adm.ok("create", model="testcart",
                                options={"publish_hz": 20}))["instance"]
            obs = await Client.connect(host, token=OBS)
            r = await obs.req("subscribe", instance=iid, rate=0)
            self.assertEqual((r["type"], r["code"]), ("error", "forbidden"))
            info = next(i for i in (await adm.ok("list_instances"))["instances"]
                        if i["id"] == iid)
            self.assertEqual(info["publish_hz"], 20)  # untouched by the refused request
            opr = await Client.connect(host, token=OPR)
            await opr.ok("subscribe", instance=iid, rate=0)
            for c in (adm, obs, opr):
                await c.close()
        finally:
            self.assertEqual(host.close(), 0)

    async def test_publication_rate_lowered_when_the_raiser_leaves(self):
        host = Host(HOST_BIN, {"tokens": TOKENS, "session_grace_s": 0})
        try:
            adm = await Client.connect(host, token=ADM)
            iid = (await adm.ok("create", model="testcart",
                                options={"publish_hz": 20}))["instance"]

            async def publish_hz():
                return next(i for i in (await adm.ok("list_instances"))["instances"]
                            if i["id"] == iid)["publish_hz"]
            a = await Client.connect(host, token=OBS)
            b = await Client.connect(host, token=OBS)
            await a.ok("subscribe", instance=iid, rate=100)
            self.assertEqual(await publish_hz(), 100)
            await b.ok("subscribe", instance=iid, rate=50)
            await a.ok("unsubscribe", instance=iid)
            self.assertEqual(await publish_hz(), 50)  # b still needs 50
            await b.ok("subscribe", instance=iid, rate=200)  # re-subscribe raises it
            self.assertEqual(await publish_hz(), 200)
            await b.close()  # leaving (grace 0: the session ends) lowers it again
            await adm.wait_for(lambda: host.metrics()["fieldsim_gateway_subscriptions"] == 0,
                               what="the session to end")
            self.assertEqual(await publish_hz(), 20)
            await a.close()
            await adm.close()
        finally:
            self.assertEqual(host.close(), 0)


class Config(unittest.TestCase):
    """What the gateway refuses to start with beyond loopback, and that its
    messages never show a token. 192.0.2.1 (TEST-NET-1) stands for any
    non-loopback address: the refusals come before any listening."""

    def start(self, cfg):
        return subprocess.run([HOST_BIN, "--config", json.dumps(dict({"port": 0}, **cfg)),
                               "--timeout", "5"], stdin=subprocess.DEVNULL,
                              capture_output=True, timeout=20)

    def test_refusals_beyond_loopback(self):
        lan = {"bind": "192.0.2.1"}
        short = [{"token": "s" * 15, "role": "admin", "name": "short-one"}]
        example = [{"token": "example-admin-token", "role": "admin", "name": "ex"}]
        for cfg, why in (({}, b"tokens"), ({"tokens": short}, b"shorter than 16"),
                         ({"tokens": example}, b"example token"),
                         ({"tokens": TOKENS, "origins": ["*"]}, b"origins")):
            p = self.start(dict(lan, **cfg))
            self.assertNotEqual(p.returncode, 0, cfg)
            self.assertIn(why, p.stderr, cfg)
            for t in [t["token"] for t in short + example + TOKENS]:
                self.assertNotIn(t.encode(), p.stderr + p.stdout)

    def test_container_config_ships_no_tokens(self):
        path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "docker",
                            "fieldsimd.json")
        with open(path) as f:
            gw = json.load(f)["gateway"]
        self.assertNotIn("tokens", gw)
        self.assertNotIn("*", gw.get("origins", []))
        self.assertIn("tls", gw)
        # Without the operator's tokens file it does not start.
        p = self.start(dict(gw, bind="192.0.2.1", port=0,
                            tokens_file="/nonexistent/fieldsim_tokens"))
        self.assertNotEqual(p.returncode, 0)
        self.assertIn(b"tokens_file", p.stderr)

    def test_tokens_file(self):
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
            json.dump(TOKENS, f)
        try:
            host = Host(HOST_BIN, {"tokens_file": f.name}, stderr=subprocess.PIPE)

            async def check():
                c = await Client.connect(host, token=OPR)
                self.assertEqual(c.hello["role"], "operator")
                bad = await Client.connect(host, token=OPR[:-1] + "x")
                self.assertEqual(bad.hello["code"], "unauthenticated")
                await c.close()
                await bad.close()
            asyncio.run(check())
            self.assertEqual(host.close(), 0)
            log = host.proc.stderr.read()
            host.proc.stderr.close()
            for t in (OBS, OPR, ADM, OPR[:-1] + "x"):
                self.assertNotIn(t.encode(), log)
            # a broken file: refused, and the message quotes none of it
            with open(f.name, "w") as g:
                g.write('[{"token": "%s", "role": "admin"' % ADM)
            p = self.start({"tokens_file": f.name})
            self.assertNotEqual(p.returncode, 0)
            self.assertIn(b"tokens_file", p.stderr)
            self.assertNotIn(ADM.encode(), p.stderr)
        finally:
            os.unlink(f.name)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--host", required=True)
    args, rest = ap.parse_known_args()
    HOST_BIN = args.host
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
