"""Test helpers for the gateway: start the test host or a real fieldsimd,
talk fieldsim.v1.

Uses Python's websockets library (not our code) as the WebSocket client.
"""
import asyncio
import base64
import json
import os
import re
import signal
import socket
import struct
import subprocess
import time
import urllib.request

import websockets

SUBPROTOCOL = "fieldsim.v1"


class Host:
    """gw_test_host on a free loopback port; stops by itself after timeout."""

    def __init__(self, binary, config=None, timeout=120, workers=1, extra_args=(), env=None,
                 stderr=None):
        cfg = {"port": 0}
        cfg.update(config or {})
        # ASan's quarantine keeps its default size: the memory-bound tests
        # read the live heap (heap_bytes), which a quarantine does not move.
        env = dict(env or os.environ)
        self.proc = subprocess.Popen(
            [binary, "--config", json.dumps(cfg), "--timeout", str(timeout),
             "--workers", str(workers)] + list(extra_args),
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=stderr, env=env)
        line = self.proc.stdout.readline().decode()
        if not line.startswith("PORT "):
            self.proc.kill()
            raise RuntimeError("test host did not start: %r" % line)
        self.port = int(line.split()[1])
        self.scheme = "wss" if "tls" in cfg else "ws"
        self.url = "%s://127.0.0.1:%d/" % (self.scheme, self.port)

    def http(self, path, ctx=None):
        scheme = "https" if self.scheme == "wss" else "http"
        with urllib.request.urlopen("%s://127.0.0.1:%d%s" % (scheme, self.port, path),
                                    timeout=5, context=ctx) as r:
            return r.status, r.headers.get("content-type"), r.read().decode()

    def metrics(self):
        out = {}
        for line in self.http("/metrics")[2].splitlines():
            if line and not line.startswith("#"):
                k, v = line.rsplit(" ", 1)
                out[k] = float(v)
        return out

    def heap_bytes(self):
        """The host's live heap (tests/gateway/heap_in_use.h): what a queue
        or a leak adds to, unlike RSS, which the allocator moves by itself
        (ASan's quarantine and shadow pages, glibc's retained pages)."""
        self.proc.stdin.write(b"heap\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline().decode()
        if not line.startswith("HEAP "):
            raise RuntimeError("test host did not answer heap: %r" % line)
        return int(line.split()[1])

    def rss_kib(self):
        with open("/proc/%d/status" % self.proc.pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
        return 0

    def close(self):
        """Stop cleanly; returns the exit code (nonzero under a sanitizer error)."""
        if self.proc.poll() is None:
            self.proc.stdin.close()
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                return -9
        return self.proc.returncode


def gateway_port(proc, timeout=20, lines=None):
    """The port a starting fieldsimd's gateway announces on its stderr
    ("gateway http://127.0.0.1:N/"), or None if it exits or says nothing of
    the kind within timeout s. The lines read are appended to `lines`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        line = proc.stderr.readline().decode(errors="replace")
        if not line:
            return None
        if lines is not None:
            lines.append(line)
        m = re.search(r"gateway http://127\.0\.0\.1:(\d+)/", line)
        if m:
            return int(m.group(1))
    return None


class Fieldsimd:
    """A real fieldsimd with a config of its own (written into workdir), no
    DDS, one worker; the gateway port from its log. Has what Client.connect
    needs of a host (scheme, url)."""

    def __init__(self, binary, cfg, workdir):
        self.path = os.path.join(workdir, "fieldsimd.json")
        with open(self.path, "w") as f:
            json.dump(cfg, f)
        self.proc = subprocess.Popen([binary, "--config", self.path, "--no-dds", "--workers", "1"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.port = gateway_port(self.proc)
        if self.port is None:
            self.proc.kill()
            self.proc.wait()
            raise RuntimeError("fieldsimd did not start")
        self.scheme = "ws"
        self.url = "ws://127.0.0.1:%d/" % self.port

    def stop(self):
        """SIGTERM; returns the exit code (raises if it does not exit in 20 s)."""
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise
        return self.proc.returncode


# How long a request waits for its reply by default. Every request with an
# id gets exactly one answer, so a reply that never comes must fail the test,
# not hang it; but on a machine loaded 10-30 deep (CI beside other builds) a
# create or a stepping request of 1000 steps has taken well over 5 s. A test
# whose op is slower still (a report, a recording's stop) passes its own
# _timeout; Client.connect(timeout=...) sets a client's default.
REQUEST_TIMEOUT_S = 30.0


class Client:
    """One WebSocket client. Replies/errors are matched by request id;
    states, directory snapshots and events are kept in lists."""

    def __init__(self, ws, timeout=REQUEST_TIMEOUT_S):
        self.ws = ws
        self.timeout = timeout  # s: a request's default wait for its reply
        self.next_id = 1
        self.states = []
        self.states_of = {}  # instance -> its states, in order (the same dicts)
        self.directories = []
        self.events = []
        self.others = []  # replies/errors without an id
        self.pending = {}
        self.new_state = asyncio.Event()  # set on every state (benchmarks)
        self.session = None
        self.reader = asyncio.get_event_loop().create_task(self._read())

    @classmethod
    async def connect(cls, host, token=None, session=None, hello=True,
                      timeout=REQUEST_TIMEOUT_S, **kw):
        kw.setdefault("ssl", None if host.scheme == "ws" else _insecure_ctx())
        if kw["ssl"] is None:
            del kw["ssl"]
        # No keepalive pings from the client library (its default: every
        # 20 s, closing with 1011 when a pong takes 20 s): a test client
        # starved of CPU on a loaded machine closed its own connections that
        # way. The gateway's pings (ping_s, hangup_s) are what is tested.
        kw.setdefault("ping_interval", None)
        ws = await websockets.connect(host.url, subprotocols=[SUBPROTOCOL],
                                      max_size=2 ** 22, **kw)
        c = cls(ws, timeout)
        if hello:
            args = {}
            if token is not None:
                args["token"] = token
            if session is not None:
                args["session"] = session
            r = await c.req("hello", **args)
            if r.get("type") == "reply":
                c.session = r["session"]
            c.hello = r
        return c

    async def _read(self):
        try:
            async for text in self.ws:
                m = json.loads(text)
                t = m.get("type")
                if t == "state":
                    self.states.append(m)
                    self.states_of.setdefault(m.get("instance"), []).append(m)
                    self.new_state.set()
                elif t == "directory":
                    self.directories.append(m)
                elif t == "event":
                    self.events.append(m)
                elif "id" in m and m["id"] in self.pending:
                    self.pending.pop(m["id"]).set_result(m)
                else:
                    self.others.append(m)
        except websockets.ConnectionClosed:
            pass

    async def send_raw(self, text):
        await self.ws.send(text)

    async def req(self, op, _timeout=None, **fields):
        """Send a request and return its reply or error; raises
        asyncio.TimeoutError if none comes within _timeout s (the client's
        default when None)."""
        rid = self.next_id
        self.next_id += 1
        msg = {"op": op, "id": rid}
        msg.update(fields)
        fut = asyncio.get_event_loop().create_future()
        self.pending[rid] = fut
        await self.ws.send(json.dumps(msg))
        return await asyncio.wait_for(fut, self.timeout if _timeout is None else _timeout)

    async def ok(self, op, _timeout=None, **fields):
        r = await self.req(op, _timeout, **fields)
        assert r["type"] == "reply", "%s failed: %r" % (op, r)
        return r

    async def wait_for(self, pred, timeout=5.0, what="condition"):
        deadline = asyncio.get_event_loop().time() + timeout
        while True:
            v = pred()
            if v:
                return v
            if asyncio.get_event_loop().time() > deadline:
                raise AssertionError("timed out waiting for " + what)
            await asyncio.sleep(0.01)

    async def wait_state(self, pred, timeout=5.0, what="state"):
        return await self.wait_for(
            lambda: next((s for s in reversed(self.states) if pred(s)), None), timeout, what)

    async def close(self):
        await self.ws.close()
        self.reader.cancel()


def _insecure_ctx():
    import ssl
    ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_CLIENT)
    ctx.check_hostname = False
    ctx.verify_mode = ssl.CERT_NONE
    return ctx


class RawClient:
    """A deliberately bad client over a plain socket: does the upgrade by
    hand, then sends what it likes and reads only when told (or never)."""

    def __init__(self, port, rcvbuf=None, origin=None):
        self.s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        if rcvbuf:
            self.s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, rcvbuf)
        self.s.connect(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        req = ("GET / HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\n"
               "Connection: Upgrade\r\nSec-WebSocket-Key: %s\r\n"
               "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: %s\r\n" %
               (port, key, SUBPROTOCOL))
        if origin:
            req += "Origin: %s\r\n" % origin
        self.s.sendall((req + "\r\n").encode())
        resp = b""
        while b"\r\n\r\n" not in resp:
            chunk = self.s.recv(1)
            if not chunk:
                break
            resp += chunk
        self.status = int(resp.split(b" ")[1]) if resp else 0

    def send_frame(self, payload, opcode=1):
        if isinstance(payload, str):
            payload = payload.encode()
        mask = os.urandom(4)
        n = len(payload)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([0x80 | n])
        elif n < 65536:
            head += bytes([0x80 | 126]) + struct.pack(">H", n)
        else:
            head += bytes([0x80 | 127]) + struct.pack(">Q", n)
        body = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        self.s.sendall(head + mask + body)

    def read_all(self, timeout):
        """Read until EOF or timeout; returns (bytes, eof)."""
        self.s.settimeout(timeout)
        data = b""
        try:
            while True:
                chunk = self.s.recv(65536)
                if not chunk:
                    return data, True
                data += chunk
        except (socket.timeout, ConnectionResetError):
            return data, False

    def close(self):
        self.s.close()
