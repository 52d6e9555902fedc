#!/bin/sh
# step-instructions.sh — instructions per model step under callgrind: a
# measure of step cost that does not move with the machine's load (a
# benchmark, not a test; it asserts nothing).
#
#   scripts/step-instructions.sh [BUILD_DIR] [STEPS]   (default build/release, 2000)
#
# Counts only inside fs_fw_step / fs_shovel_step (callgrind --toggle-collect)
# over STEPS steps of the `bench` scenarios of fieldsim-model and prints
# instructions per step for each forwarder mode and the shovel's default.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build/release}
case $B in /*) ;; *) B=$ROOT/$B ;; esac
N=${2:-2000}
MODEL=$B/server/modeltool/fieldsim-model
command -v valgrind > /dev/null || { echo "step-instructions: valgrind not installed" >&2; exit 1; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# count FUNCTION ARGS...: instructions per call of FUNCTION over N steps.
count() {
    fn=$1
    shift
    valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" --toggle-collect="$fn" \
        "$MODEL" "$@" --steps "$N" --repeats 1 --no-mujoco > /dev/null 2>&1
    total=$(sed -n 's/^summary: *//p;s/^totals: *//p' "$TMP/cg.out" | head -n 1)
    echo $((total / N))
}

printf '%-34s %14s\n' "configuration (dt = 1 ms)" "instr/step"
for v in 3dof 5dof 6dof 8dof; do
    printf '%-34s %14s\n' "forwarder $v setpoint" "$(count fs_fw_step forwarder bench --only $v --control setpoint)"
done
for c in joystick hydraulic; do
    printf '%-34s %14s\n' "forwarder 8dof $c" "$(count fs_fw_step forwarder bench --only 8dof --control $c)"
done
printf '%-34s %14s\n' "shovel (all bench configurations)" "$(count fs_shovel_step shovel bench)"
