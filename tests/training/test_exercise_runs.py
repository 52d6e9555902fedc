#!/usr/bin/env python3
"""Every shipped exercise, run by the scripted operators of fieldsim-model:
the good operator (the machine's own controllers) scores above the careless
one (full deflections, random jerks); each run's live score equals the
offline score of its recording (fieldsim-model exits 1 otherwise); scoring
the same recording twice gives the same result, equal to the live one."""
import argparse
import glob
import html.parser
import json
import os
import subprocess
import sys
import tempfile


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {p.returncode}: {p.stderr.strip()}")
    return json.loads(p.stdout)


class ReportPage(html.parser.HTMLParser):
    """What a reader of the HTML report sees: the score cell, the plots,
    the rows of the fired-rules table, the links."""

    def __init__(self):
        super().__init__()
        self.score, self.polylines, self.links, self.event_rows = None, [], [], 0
        self._in_score, self._table = False, None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "td" and a.get("id") == "score":
            self._in_score = True
        if tag == "polyline":
            self.polylines.append(a["points"].split())
        if tag == "a":
            self.links.append(a.get("href"))
        if tag == "table":
            self._table = a.get("class")
        if tag == "tr" and self._table == "events":
            self.event_rows += 1

    def handle_data(self, data):
        if self._in_score:
            self.score = float(data)
            self._in_score = False


def check_report(model, exercise, rec, tmp, name, failures):
    page, js = os.path.join(tmp, name + ".html"), os.path.join(tmp, name + "-report.json")
    p = subprocess.run([model, "report", rec, "--exercise", exercise, "--html", page, "--json",
                        js, "--trainee", "good operator"], capture_output=True, text=True,
                       timeout=600)
    if p.returncode != 0:
        failures.append(f"{name}: report exited {p.returncode}: {p.stderr.strip()}")
        return
    with open(js) as f:
        rep = json.load(f)
    doc = ReportPage()
    with open(page, encoding="utf-8") as f:
        doc.feed(f.read())
    t = rep["series"]["t"]
    if doc.score != rep["score"]:
        failures.append(f"{name}: report page score {doc.score} != {rep['score']}")
    if len(doc.polylines) != len(rep["metrics"]):
        failures.append(f"{name}: {len(doc.polylines)} plots for {len(rep['metrics'])} metrics")
    if any(len(pl) != len(t) for pl in doc.polylines):
        failures.append(f"{name}: a plot does not have one point per sample")
    if doc.event_rows - 1 != len(rep["events"]):  # minus the header row
        failures.append(f"{name}: {doc.event_rows - 1} fired-rule rows, {len(rep['events'])} events")
    if rec not in doc.links or rep["trainee"] != "good operator":
        failures.append(f"{name}: no link to the recording or no trainee")
    # one sample per 0.1 s of the run, from 0 up to its end
    if abs(len(t) - (int(rep["duration_s"] / 0.1 + 1e-9) + 1)) > 1 or \
            any(b <= a for a, b in zip(t, t[1:])):
        failures.append(f"{name}: {len(t)} series samples over {rep['duration_s']} s")
    # the plots end at the final values
    for m in rep["metrics"]:
        if rep["series"][m["name"]][-1] != m["value"]:
            failures.append(f"{name}: {m['name']} series does not end at its final value")
    if t[-1] != rep["duration_s"]:
        failures.append(f"{name}: series ends at {t[-1]}, the run at {rep['duration_s']}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", required=True)
    ap.add_argument("--exercises", required=True)
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.exercises, "*.json")))
    if len(files) < 6:
        sys.exit(f"FAIL: only {len(files)} exercises in {a.exercises}")
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for f in files:
            name = os.path.basename(f)[:-5]
            res = {}
            for op in ("good", "careless"):
                rec = os.path.join(tmp, f"{name}-{op}.mcap")
                res[op] = run([a.model, "exercise", "run", f, "--operator", op, "--record", rec])
                assert res[op]["exercise"] == name
                # the breakdown adds up to the score
                total = res[op]["base"] + sum(r["total"] for r in res[op]["rules"])
                if total != res[op]["score"]:
                    failures.append(f"{name} {op}: breakdown {total} != score {res[op]['score']}")
            good, careless = res["good"]["score"], res["careless"]["score"]
            print(f"{name}: good {good}, careless {careless}")
            if not good > careless:
                failures.append(f"{name}: good {good} is not above careless {careless}")
            rec = os.path.join(tmp, f"{name}-good.mcap")
            once = run([a.model, "score", rec, "--exercise", f])
            twice = run([a.model, "score", rec, "--exercise", f])
            if once != twice:
                failures.append(f"{name}: two scorings of one recording differ")
            for key in ("score", "goal", "goal_t", "duration_s", "metrics", "rules", "events"):
                if once[key] != res["good"][key]:
                    failures.append(f"{name}: offline {key} differs from the live one")
            check_report(a.model, f, rec, tmp, name, failures)
    if failures:
        sys.exit("FAIL:\n  " + "\n  ".join(failures))
    print("ok")


if __name__ == "__main__":
    main()
