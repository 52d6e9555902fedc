#!/bin/sh
# engine-instructions.sh — what the engine adds to each instance-step, in
# instructions and simulated cache misses (callgrind), apart from the model
# step and the publication: figures the machine's load does not move.
#
#   scripts/engine-instructions.sh [BUILD_DIR] [N] [ROUNDS] [LAYOUTS]
#                                  (build/release, 500, 12, "default private-ungrouped paced")
#
# Runs `fieldsim-bench-engine --machines mixed --instances N --workers 1
# --batch ROUNDS` under callgrind with a simulated Zen 3 core (32 KB L1d,
# 512 KB L2 as the last level, so "L2 miss" is a line fetched from L3 or
# memory), once with the engine's defaults (shared params, grouped order) and
# once with --private-params --ungrouped. In --batch mode each round is one
# worker pass that steps every instance once in its stepping order, as at a
# shared 1 kHz deadline, with no clock in the loop. From the worker thread's
# call tree, per instance-step:
#   model   the model step functions (everything step_once calls but the mailbox)
#   engine  the worker loop without the model step and the publication
#   publish fs_publish_state (observe, listeners, snapshot), per publication;
#           in --batch every step is published (it ends a batch), at 50 Hz
#           of a 1 kHz instance it is one step in 20
# The "paced" layout runs the instances on the clock instead (the path a
# 1 kHz instance takes: deadlines, lateness, cost timing, periodic
# publication), slowed to rtf 0.002 so that the simulated CPU keeps its
# deadlines, for 4 s (8 steps per instance) with publication at 50 Hz of sim
# time (0.1 Hz of wall time); its counts include the worker's sleeps'
# bookkeeping, not the sleeps.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build/release}
N=${2:-500}
ROUNDS=${3:-12}
LAYOUTS=${4:-default private-ungrouped paced}
ENG=$B/tests/engine/fieldsim-bench-engine
[ -x "$ENG" ] || { echo "engine-instructions: $ENG not built" >&2; exit 1; }
command -v valgrind > /dev/null || { echo "engine-instructions: valgrind not installed" >&2; exit 1; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
PY=/usr/bin/python3
[ -x $PY ] || PY=python3

echo "fieldsim-bench-engine --machines mixed --instances $N --workers 1 --batch $ROUNDS (paced:"
echo "--rtf 0.002 --publish-hz 0.1 --seconds 4) under"
echo "callgrind --cache-sim=yes --D1=32768,8,64 --LL=524288,8,64; per instance-step:"
for layout in $LAYOUTS; do
    flags="--batch $ROUNDS"
    [ $layout = private-ungrouped ] && flags="--batch $ROUNDS --private-params --ungrouped"
    [ $layout = paced ] && flags="--rtf 0.002 --publish-hz 0.1 --seconds 4"
    # shellcheck disable=SC2086 # flags is a list
    valgrind --tool=callgrind --cache-sim=yes --D1=32768,8,64 --LL=524288,8,64 \
        --callgrind-out-file="$TMP/$layout.out" "$ENG" --machines mixed --instances "$N" \
        --workers 1 $flags > "$TMP/$layout.txt" 2> "$TMP/$layout.err" ||
        { echo "engine-instructions: callgrind run failed:"; tail -n 5 "$TMP/$layout.err"; exit 1; }
    callgrind_annotate --inclusive=yes --tree=calling "$TMP/$layout.out" > "$TMP/$layout.ann" 2> /dev/null
    $PY - "$TMP/$layout.ann" "$layout" <<'EOF'
import re, sys

path, layout = sys.argv[1], sys.argv[2]
events = None
blocks = {}  # function -> (inclusive costs, [(callee, calls, costs)])
cur = None

def nums(head):
    head = re.sub(r"\([^)]*\)", "", head)
    return [0 if t == "." else int(t.replace(",", "")) for t in head.split()]

for line in open(path):
    if line.startswith("Events shown:"):
        events = line.split(":", 1)[1].split()
        continue
    m = re.search(r"\*\s+\S*?:([\w.]+) \[", line)
    if m:
        cur = m.group(1)
        if cur in blocks:  # a function seen twice (two objects): keep the first
            cur = None
        else:
            blocks[cur] = (nums(line[: m.start()]), [])
        continue
    m = re.search(r">\s+\S*?:([\w.]+) \(([\d,]+)x\) \[", line)
    if m and cur:
        blocks[cur][1].append((m.group(1), int(m.group(2).replace(",", "")), nums(line[: m.start()])))
    elif not line.strip():
        cur = None

def need(name):
    if name not in blocks:
        sys.exit(f"engine-instructions: no {name} in the call tree (inlined? a Release build is expected)")
    return blocks[name]

wm, _ = need("worker_main")
so, so_calls = need("step_once")
pub, _ = need("fs_publish_state")

def calls_of(name):  # every call edge into it (inlined callers show as their host)
    return sum(c for caller, (_, cs) in blocks.items() if caller != name for f, c, _ in cs if f == name)

steps = calls_of("step_once")
pubs = calls_of("fs_publish_state")
pub_cost = pub
model = [sum(v[i] for f, _, v in so_calls if not f.startswith("fs_mailbox")) for i in range(len(events))]
engine = [wm[i] - model[i] - pub_cost[i] for i in range(len(events))]
idx = {e: i for i, e in enumerate(events)}

def row(label, v, n):
    ir = v[idx["Ir"]] / n
    d1 = (v[idx["D1mr"]] + v[idx["D1mw"]]) / n
    l2 = (v[idx["DLmr"]] + v[idx["DLmw"]]) / n
    i1 = v[idx["I1mr"]] / n
    print(f"  {layout:17s} {label:8s} {ir:9.0f} instructions, {d1:6.1f} L1d misses, {l2:6.1f} L2 misses, {i1:6.1f} L1i misses")

print(f"  {layout}: {steps} instance-steps, {pubs} publications")
row("model", model, steps)
row("engine", engine, steps)
row("publish", pub_cost, pubs)
EOF
done
