#!/usr/bin/env python3
"""/metrics follows the Prometheus text format: every answer is parsed by
an independent implementation (prometheus_client's parser, Debian's
python3-prometheus-client), and the families the deployment docs name are
there with sane values: fieldsim_build_info with the CMake project version,
the process_* family, fieldsim_instances by machine and server, one
fieldsim_gateway_closed_total with a reason label, per-instance series whose
counters move. A sim host without a gateway serves /metrics and /healthz on
a port of its own (--metrics-port) and nothing else. Loopback, no DDS.
"""
import argparse
import re
import signal
import subprocess
import sys
import time
import unittest
import urllib.error
import urllib.request

from prometheus_client.parser import text_string_to_metric_families

FIELDSIMD = VERSION = None


def start(*args):
    p = subprocess.Popen([FIELDSIMD, "--no-dds", "--workers", "1"] + list(args),
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         text=True)
    deadline = time.monotonic() + 20
    while time.monotonic() < deadline:
        line = p.stderr.readline()
        m = re.search(r"(?:gateway|metrics) http://127\.0\.0\.1:(\d+)/", line)
        if m:
            return p, int(m.group(1))
        if not line and p.poll() is not None:
            break
    p.kill()
    raise RuntimeError("fieldsimd did not start")


def scrape(port):
    with urllib.request.urlopen("http://127.0.0.1:%d/metrics" % port, timeout=10) as r:
        assert r.headers["content-type"].startswith("text/plain; version=0.0.4"), r.headers
        text = r.read().decode()
    fams = {f.name: f for f in text_string_to_metric_families(text)}  # raises if malformed
    return fams


def samples(fam, name=None):
    return [s for s in fam.samples if name is None or s.name == name]


class Metrics(unittest.TestCase):
    def stop(self, p):
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=20)

    def check_common(self, fams, role):
        bi = samples(fams["fieldsim_build_info"])
        self.assertEqual(len(bi), 1)
        self.assertEqual(bi[0].labels, {"version": VERSION, "role": role})
        self.assertEqual(bi[0].value, 1)
        self.assertEqual(fams["process_cpu_seconds"].type, "counter")
        self.assertGreater(samples(fams["process_resident_memory_bytes"])[0].value, 1 << 20)
        self.assertGreater(samples(fams["process_open_fds"])[0].value, 2)
        self.assertGreaterEqual(samples(fams["process_max_fds"])[0].value,
                                samples(fams["process_open_fds"])[0].value)
        st = samples(fams["process_start_time_seconds"])[0].value
        self.assertLess(abs(st - time.time()), 120, "start time %f vs now %f" % (st, time.time()))
        inst = samples(fams["fieldsim_instances"])
        by = {(s.labels["machine"], s.labels["server"]): s.value for s in inst}
        # the embedded config boots one forwarder and one shovel
        self.assertEqual(by, {("forwarder", "local"): 1, ("shovel", "local"): 1})

    def test_gateway_metrics(self):
        p, port = start("--port", "0")
        try:
            t_a = time.monotonic()
            a = scrape(port)
            self.check_common(a, "gateway")
            closed = samples(a["fieldsim_gateway_closed"], "fieldsim_gateway_closed_total")
            self.assertEqual({s.labels["reason"] for s in closed},
                             {"too_large", "policy", "overflow"})
            self.assertNotIn("fieldsim_gateway_closed_policy", a)  # one name, not three
            time.sleep(1.2)  # /metrics lists at most once a second
            b = scrape(port)
            t_b = time.monotonic()
            steps = lambda f: {s.labels["instance"]: s.value
                               for s in samples(f["fieldsim_instance_steps"],
                                                "fieldsim_instance_steps_total")}
            sa, sb = steps(a), steps(b)
            self.assertEqual(sorted(sa), sorted(sb))
            for i in sa:  # 1 kHz at real time: over a second more steps, never fewer
                self.assertGreater(sb[i], sa[i] + 100, i)
            rtf = samples(b["fieldsim_instance_rtf"])
            self.assertTrue(all(s.value == 1 for s in rtf), rtf)
            # The step time, in seconds: positive, and the steps taken between the
            # scrapes cannot have cost more wall time than passed between them (one
            # worker steps an instance at a time; x2 for the smoothing) -- a cost
            # in the wrong unit (us, ns) breaks this by orders of magnitude.
            self.assertEqual(b["fieldsim_instance_step_seconds"].type, "gauge")
            cost = {s.labels["instance"]: s.value
                    for s in samples(b["fieldsim_instance_step_seconds"])}
            self.assertEqual(sorted(cost), sorted(sb))
            for i in sb:
                self.assertGreater(cost[i], 0, i)
                self.assertLess(cost[i] * (sb[i] - sa[i]), 2 * (t_b - t_a), i)
        finally:
            self.stop(p)

    def test_sim_host_serves_metrics_on_its_own_port(self):
        p, port = start("--no-gateway", "--metrics-port", "0")
        try:
            self.check_common(scrape(port), "server")
            with urllib.request.urlopen("http://127.0.0.1:%d/healthz" % port, timeout=5) as r:
                self.assertEqual(r.read(), b"ok\n")
            with self.assertRaises(urllib.error.HTTPError) as e:
                urllib.request.urlopen("http://127.0.0.1:%d/" % port, timeout=5)
            self.assertEqual(e.exception.code, 404)  # no station, no files
            # and no WebSocket: the upgrade is refused
            import socket
            s = socket.create_connection(("127.0.0.1", port), timeout=5)
            s.sendall(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\n"
                      b"Connection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                      b"Sec-WebSocket-Version: 13\r\nSec-WebSocket-Protocol: fieldsim.v1\r\n\r\n")
            head = s.recv(4096)
            s.close()
            self.assertNotIn(b" 101 ", head.split(b"\r\n")[0])
        finally:
            self.stop(p)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--fieldsimd", required=True)
    ap.add_argument("--version", required=True)
    a, rest = ap.parse_known_args()
    FIELDSIMD, VERSION = a.fieldsimd, a.version
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
