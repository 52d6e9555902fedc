#!/usr/bin/env python3
"""fieldsim-model's time-series output in its three formats, each read by an
independent reader: CSV with Python's csv module (a header of "name [unit]"
cells, the units checked against a hand-written list from the models'
documentation), JSON Lines with Python's json module in strict mode (NaN and
Infinity refused: non-finite values must be null), MCAP with @mcap/core
(node, read_series.mjs: CRCs, schema, messages). The three carry the same
samples: CSV to its 10 significant digits, JSON Lines and MCAP exactly.
The format follows --format or the output file's extension.
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

A = None
MAGIC = b"\x89MCAP0\r\n"
HEADER_CELL = re.compile(r"^([a-z_0-9]+(?:\[\d+\])?)(?: \[([^\]]+)\])?$")

# Units of the columns, from docs/models.md's field lists (hand-written, not
# read from the program).
UNITS = {
    "forwarder": {"t": "s", "q[0]": "rad", "q[1]": "rad", "q[2]": "rad", "q[3]": "rad",
                  "q[4]": "rad", "tip_speed": "m/s", "base[0]": "m", "base[1]": "rad",
                  "base[2]": "rad"},
    "shovel": {"t": "s", "q[0]": "rad", "q[1]": "rad", "q[2]": "m", "payload": "kg",
               "phase": "1"},
}
FIELDS = {"forwarder": "q,tip_speed,base", "shovel": "q,payload,phase"}
DURATION = {"forwarder": "1", "shovel": "0.5"}


def strict_json(line):
    def refuse(name):
        raise ValueError("non-JSON constant %s" % name)
    return json.loads(line, parse_constant=refuse)


def run(*args, **kw):
    r = subprocess.run(list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120, **kw)
    if r.returncode != 0:
        raise AssertionError("%s: status %d: %s" % (args, r.returncode, r.stderr.decode()[-2000:]))
    return r.stdout


def node_read(path):
    out = run(A.node, os.path.join(A.node_dir, "read_series.mjs"), path, cwd=A.node_dir)
    return [json.loads(line) for line in out.decode().splitlines() if line]


def csv_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = []
    for cell in rows[0]:
        m = HEADER_CELL.match(cell)
        assert m, "header cell %r is not 'name [unit]'" % cell
        header.append((m.group(1), m.group(2) or ""))
    return header, [[float(x) for x in r] for r in rows[1:]]


def flatten(obj, names):
    """The values of a JSON record in the order of CSV column names."""
    out = []
    for n in names:
        m = re.match(r"^(\w+)\[(\d+)\]$", n)
        out.append(obj[m.group(1)][int(m.group(2))] if m else obj[n])
    return out


class Formats(unittest.TestCase):
    def setUp(self):
        self.d = tempfile.mkdtemp(prefix="fs-model-output.")

    def tearDown(self):
        shutil.rmtree(self.d)

    def simulate(self, machine, *extra):
        return run(A.model, machine, "simulate", "-T", DURATION[machine], "--rate", "20",
                   "--fields", FIELDS[machine], *extra)

    def check_machine(self, machine):
        p = lambda name: os.path.join(self.d, name)
        for ext in ("csv", "jsonl", "mcap"):
            self.simulate(machine, "-o", p("run." + ext))
        stdout_jsonl = self.simulate(machine, "--format", "jsonl")
        self.simulate(machine, "-o", p("run.txt"), "--format", "mcap")
        self.simulate(machine, "-o", p("run.ndjson"))
        # the extension or --format picks the format
        with open(p("run.txt"), "rb") as f:
            self.assertEqual(f.read(8), MAGIC)
        with open(p("run.mcap"), "rb") as f:
            self.assertEqual(f.read(8), MAGIC)
        with open(p("run.jsonl"), "rb") as f:
            file_jsonl = f.read()
        self.assertEqual(stdout_jsonl, file_jsonl)
        with open(p("run.ndjson"), "rb") as f:
            self.assertEqual(f.read(), file_jsonl)

        header, rows = csv_rows(p("run.csv"))
        names = [n for n, _ in header]
        self.assertEqual(dict(header), UNITS[machine])
        self.assertEqual(len(rows), 20 * float(DURATION[machine]) + 1)
        jl = [strict_json(line) for line in file_jsonl.decode().splitlines()]
        self.assertEqual(len(jl), len(rows))
        mc = node_read(p("run.mcap"))
        self.assertEqual(len(mc), len(rows))
        self.assertEqual(mc[0]["topic"], "/%s/observation" % machine)
        props = mc[0]["schema"]["properties"]
        self.assertIn("[rad", props["q"].get("description", ""))
        moved = False
        for row, j, m in zip(rows, jl, mc):
            self.assertEqual(m["data"], j)  # 17 digits both: the same doubles
            self.assertEqual(int(m["log_time"]), round(j["t"] * 1e9))
            for c, v in zip(row, flatten(j, names)):
                self.assertTrue(math.isclose(c, v, rel_tol=1e-9, abs_tol=1e-300), (c, v))
            moved |= any(abs(a - b) > 1e-9 for a, b in zip(flatten(j, names)[1:],
                                                          flatten(jl[0], names)[1:]))
        self.assertTrue(moved, "the samples change over the run (not a constant)")

    def test_forwarder(self):
        self.check_machine("forwarder")

    def test_shovel(self):
        self.check_machine("shovel")

    def test_non_finite_values(self):
        run(A.nonfinite, self.d)
        nan, inf = float("nan"), float("inf")
        # series_nonfinite.c's rows: t, x[0..2], y, hits
        want = [[0.0, 1.5, nan, -2.25, inf, 7], [0.5, -inf, 0.1, 3.0, 1e-300, 8],
                [1.0, 0.0, -0.0, 1e300, nan, 4294967295]]
        header, rows = csv_rows(os.path.join(self.d, "nonfinite.csv"))
        self.assertEqual(header, [("t", "s"), ("x[0]", "m"), ("x[1]", "rad"), ("x[2]", "1"),
                                  ("y", "m/s"), ("hits", "")])
        as_json = lambda v: None if isinstance(v, float) and not math.isfinite(v) else v
        with open(os.path.join(self.d, "nonfinite.jsonl")) as f:
            jl = [strict_json(line) for line in f]
        mc = [m["data"] for m in node_read(os.path.join(self.d, "nonfinite.mcap"))]
        names = [n for n, _ in header]
        for w, c, j, m in zip(want, rows, jl, mc):
            for wv, cv in zip(w, c):  # CSV: the C library's nan/inf spellings
                self.assertTrue(math.isclose(wv, cv, rel_tol=1e-9) or (math.isnan(wv) and math.isnan(cv))
                                or wv == cv, (w, c))
            self.assertEqual(flatten(j, names), [as_json(v) for v in w])
            self.assertEqual(flatten(m, names), [as_json(v) for v in w])
        self.assertIsInstance(jl[2]["hits"], int)
        self.assertEqual(math.copysign(1, jl[2]["x"][1]), -1.0)  # -0.0 kept

    def test_bad_format(self):
        r = subprocess.run([A.model, "forwarder", "simulate", "-T", "0.1", "--format", "xml"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.assertEqual(r.returncode, 2)
        self.assertIn(b"--format xml", r.stderr)
        r = subprocess.run([A.model, "forwarder", "simulate", "-T", "0.1", "--format", "mcap"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.assertEqual((r.returncode, r.stdout), (1, b""))
        self.assertIn(b"needs a file", r.stderr)


def prepare_node(src_dir, node_dir):
    os.makedirs(node_dir, exist_ok=True)
    for f in ("package.json", "package-lock.json", "read_series.mjs"):
        shutil.copy(os.path.join(src_dir, f), node_dir)
    if not os.path.isdir(os.path.join(node_dir, "node_modules", "@mcap", "core")):
        subprocess.run(["npm", "ci", "--no-audit", "--no-fund", "--loglevel=error"], cwd=node_dir,
                       check=True)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", required=True)
    ap.add_argument("--nonfinite", required=True)
    ap.add_argument("--node", required=True)
    ap.add_argument("--node-dir", required=True)
    A, rest = ap.parse_known_args()
    prepare_node(os.path.dirname(os.path.abspath(__file__)), A.node_dir)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
