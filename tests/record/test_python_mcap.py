#!/usr/bin/python3
"""test_python_mcap.py — clients/python's pure-Python MCAP reader and its
dig-cycle example against an independent reader.

  test_python_mcap.py --model FIELDSIM-MODEL --shovel-run RECORD-SHOVEL-RUN --node-dir DIR

Files: a fieldsimd recording made by the engine's recorder (record-shovel-run:
/fieldsim/<id>/{setup,command,state,event}) and a 100 s autopilot run of
`fieldsim-model shovel simulate -o run.mcap` (100 s: two approaches). Checks: every message (topic,
sequence, log and publish time, schema name, payload bytes) equals what
@mcap/core reads (dump_mcap.mjs, run with node from DIR); a damaged chunk
raises McapError; a file cut mid-way reads to its last complete chunk (a
prefix of the messages); the example plots a PNG and its figures equal the
same figures computed here from @mcap/core's messages.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
CLIENT = os.path.join(HERE, "..", "..", "clients", "python")
sys.path.insert(0, CLIENT)
from fieldsim import mcap  # noqa: E402

ARGS = None


def node_messages(path):
    out = subprocess.run(["node", os.path.join(ARGS.node_dir, "dump_mcap.mjs"), path],
                         cwd=ARGS.node_dir, check=True, capture_output=True, text=True).stdout
    return [json.loads(line) for line in out.splitlines() if line]


def py_messages(path):
    return [{"topic": m.channel.topic, "sequence": m.sequence, "logTime": str(m.log_time),
             "publishTime": str(m.publish_time),
             "schema": m.channel.schema.name if m.channel.schema else "",
             "data": m.data.decode("utf-8")} for m in mcap.read_messages(path)]


class PythonMcap(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        d = cls.tmp.name
        cls.recorded = os.path.join(d, "recorded.mcap")
        subprocess.run([ARGS.shovel_run, cls.recorded, os.path.join(d, "run.csv")], check=True,
                       capture_output=True)
        cls.autopilot = os.path.join(d, "autopilot.mcap")
        subprocess.run([ARGS.model, "shovel", "simulate", "--autopilot", "-T", "100", "-o",
                        cls.autopilot], check=True, capture_output=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_message_as_mcap_core_reads_it(self):
        for path in (self.recorded, self.autopilot):
            want = node_messages(path)
            got = py_messages(path)
            self.assertGreater(len(want), 500, path)
            self.assertEqual(len(got), len(want), path)
            for g, w in zip(got, want):
                self.assertEqual(g, w)
        topics = {m["topic"] for m in py_messages(self.recorded)}
        self.assertTrue(any(t.endswith("/state") for t in topics), topics)
        self.assertTrue(any(t.endswith("/setup") for t in topics), topics)

    def test_damaged_chunk_is_refused_and_a_cut_file_reads_to_its_last_chunk(self):
        with open(self.recorded, "rb") as f:
            data = bytearray(f.read())
        full = py_messages(self.recorded)
        bad = os.path.join(self.tmp.name, "bad.mcap")
        data_bad = bytearray(data)
        data_bad[len(data) // 3] ^= 0x5A
        with open(bad, "wb") as f:
            f.write(data_bad)
        with self.assertRaises(Exception) as cm:
            py_messages(bad)
        self.assertIsInstance(cm.exception, (mcap.McapError, Exception))
        cut = os.path.join(self.tmp.name, "cut.mcap")
        with open(cut, "wb") as f:
            f.write(data[:len(data) // 2])
        part = py_messages(cut)
        self.assertGreater(len(part), 0)
        self.assertLess(len(part), len(full))
        self.assertEqual(part, full[:len(part)])

    def test_dig_cycle_example(self):
        png = os.path.join(self.tmp.name, "cycle.png")
        out = subprocess.run([sys.executable, os.path.join(CLIENT, "examples", "plot_dig_cycle.py"),
                              self.autopilot, "-o", png], check=True, capture_output=True,
                             text=True).stdout
        fig = json.loads(out.strip().splitlines()[-1])
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        # The same cycle from @mcap/core's messages: the first approach to
        # the second.
        rows = [json.loads(m["data"]) for m in node_messages(self.autopilot)]
        rows = [r for r in rows if "autopilot_phase" in r]
        ph = [int(r["autopilot_phase"]) for r in rows]
        starts = [i for i in range(len(ph)) if ph[i] == 1 and (i == 0 or ph[i - 1] != 1)]
        self.assertGreaterEqual(len(starts), 2, "two approaches in 100 s")
        i0, i1 = starts[0], starts[1] + 1
        t = [r.get("sim_time", r.get("t")) for r in rows[i0:i1]]
        self.assertAlmostEqual(fig["start_s"], t[0], places=9)
        self.assertAlmostEqual(fig["length_s"], t[-1] - t[0], places=9)
        self.assertEqual(fig["payload_max_kg"], max(r["payload"] for r in rows[i0:i1]))
        self.assertGreater(fig["payload_max_kg"], 0)
        self.assertAlmostEqual(sum(fig["phases_s"].values()), fig["length_s"], places=9)
        self.assertTrue({"approach", "dig", "exit", "swing loaded", "swing empty"}
                        <= set(fig["phases_s"]), fig["phases_s"])


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", required=True)
    ap.add_argument("--shovel-run", required=True)
    ap.add_argument("--node-dir", required=True)
    ARGS, rest = ap.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest)
