#!/usr/bin/env python3
"""Every shipped exercise, run by the scripted operators of fieldsim-model:
the good operator (the machine's own controllers) scores above the careless
one (full deflections, random jerks); each run's live score equals the
offline score of its recording (fieldsim-model exits 1 otherwise); scoring
the same recording twice gives the same result, equal to the live one."""
import argparse
import glob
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
    if failures:
        sys.exit("FAIL:\n  " + "\n  ".join(failures))
    print("ok")


if __name__ == "__main__":
    main()
