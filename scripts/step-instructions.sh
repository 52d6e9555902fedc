#!/bin/sh
# step-instructions.sh — instructions per model step under callgrind: a
# measure of step cost that does not move with the machine's load (a
# benchmark, not a test; it asserts nothing).
#
#   scripts/step-instructions.sh [BUILD_DIR] [STEPS]   (default build/release, 1000)
#
# Counts only inside fs_fw_step / fs_shovel_step (callgrind --toggle-collect)
# in the `bench` scenarios of fieldsim-model and prints instructions per step
# for each forwarder variant and mode and the shovel's configurations.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
B=${1:-$ROOT/build/release}
case $B in /*) ;; *) B=$ROOT/$B ;; esac
N=${2:-1000}
MODEL=$B/server/modeltool/fieldsim-model
command -v valgrind > /dev/null || { echo "step-instructions: valgrind not installed" >&2; exit 1; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

# total N FUNCTION ARGS...: instructions inside FUNCTION over a run of N steps.
total() {
    n=$1 fn=$2
    shift 2
    valgrind --tool=callgrind --callgrind-out-file="$TMP/cg.out" --toggle-collect="$fn" \
        "$MODEL" "$@" --steps "$n" --repeats 1 --no-mujoco > /dev/null 2>&1
    sed -n 's/^summary: *//p;s/^totals: *//p' "$TMP/cg.out" | head -n 1
}

# count FUNCTION ARGS...: instructions per step, from runs of N and 2N steps
# (the difference leaves out any steps a bench takes to reach its start
# state, e.g. the shovel's dig).
count() {
    a=$(total "$N" "$@")
    b=$(total $((2 * N)) "$@")
    echo $(((b - a) / N))
}

printf '%-40s %12s\n' "configuration (dt = 1 ms)" "instr/step"
for v in 3dof 5dof 6dof 8dof; do
    printf '%-40s %12s\n' "forwarder $v setpoint" "$(count fs_fw_step forwarder bench --only $v --control setpoint)"
done
for i in full held midstep linear; do
    for c in setpoint joystick hydraulic; do
        printf '%-40s %12s\n' "forwarder 8dof $c, integrator $i" \
            "$(count fs_fw_step forwarder bench --only 8dof --control $c --set integrator=$i)"
    done
done
printf '%-40s %12s\n' "shovel joystick digging (default)" "$(count fs_shovel_step shovel bench --config 1)"
printf '%-40s %12s\n' "shovel joystick digging, reference step" \
    "$(count fs_shovel_step shovel bench --config 1 --set reference_step=1)"
printf '%-40s %12s\n' "shovel autopilot digging" "$(count fs_shovel_step shovel bench --config 2)"
printf '%-40s %12s\n' "shovel joystick, full RK4 coupling" "$(count fs_shovel_step shovel bench --config 4)"
printf '%-40s %12s\n' "shovel joystick, generic chain body" \
    "$(count fs_shovel_step shovel bench --config 1 --set body=chain)"
