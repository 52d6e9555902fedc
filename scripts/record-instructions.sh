#!/bin/sh
# record-instructions.sh — the recorder's writer cost per recorded message
# under callgrind (instructions: a figure the machine's load does not move),
# and whether one recorder keeps up with N instances at 1 kHz recorded at
# 50 Hz on this machine (wall clock: depends on the load; say so). A
# benchmark, not a test; it asserts nothing.
#
#   scripts/record-instructions.sh [BUILD_DIR] [INSTANCES]   (default build/release, 1000)
#
# Counts only inside the writer's service passes (observe, JSON, MCAP
# framing, CRC, zstd, write) of fieldsim-bench-engine --record 50 over ten
# mixed instances, and divides by the messages it wrote.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build/release}
case $B in /*) ;; *) B=$ROOT/$B ;; esac
N=${2:-1000}
ENG=$B/tests/engine/fieldsim-bench-engine
command -v valgrind > /dev/null || { echo "record-instructions: valgrind not installed" >&2; exit 1; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cd "$TMP"
valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" --toggle-collect='service' \
    "$ENG" --machines mixed --instances 10 --seconds 3 --workers 1 --record 50 > "$TMP/run.txt" 2>&1
ir=$(sed -n 's/^summary: *//p;s/^totals: *//p' "$TMP/cg.out" | head -n 1)
msgs=$(sed -n 's/^recording at 50 Hz (states): \([0-9]*\) messages.*/\1/p' "$TMP/run.txt" | head -n 1)
echo "writer (callgrind, 10 mixed instances, 3 s at 1 kHz, states at 50 Hz): $msgs messages," \
    "$ir instructions in the writer's passes = $((ir / msgs)) instructions per message"
echo "load average now: $(cut -d' ' -f1-3 /proc/loadavg)"
"$ENG" --machines mixed --instances "$N" --seconds 4 --record 50 2>&1 | grep -E "instances:|recording at|worker 0"
