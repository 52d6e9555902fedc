#!/bin/sh
# ident_mcap_test.sh RECORD_SHOVEL_RUN FIELDSIM_MODEL WORKDIR — `shovel spectrum`
# and `shovel identify` over an MCAP recording made by the engine's recorder
# (record_shovel_run.c: voltage mode, a 2 Hz sine on the swing, a random
# binary sequence on the hoist, states at 50 Hz):
#   - the spectrum of the recorded swing voltage peaks at the sine's 2 Hz
#     (the recording's own 0.02 s interval found without --dt);
#   - the ARX fit from the recording equals the fit from the same run
#     stepped directly and written as CSV (a second path to the same numbers).
set -eu
mkdir -p "$3"
rm -f "$3"/run.*
"$1" "$3/run.mcap" "$3/run.csv"
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

"$2" shovel spectrum --mcap "$3/run.mcap" --column 'voltage_reported[0]' --lag 100 >"$3/spec.txt"
peak=$(awk -F, 'NR > 1 && $1 > 0.5 && $2 > m { m = $2; f = $1 } END { print f }' "$3/spec.txt")
awk -v f="$peak" 'BEGIN { exit !(f > 1.8 && f < 2.2) }' ||
    fail "SPA of the recorded swing voltage peaks at $peak Hz, expected 2 Hz (lobe +-0.2)"
top=$(awk -F, 'NR > 1 { f = $1 } END { print f }' "$3/spec.txt")
awk -v f="$top" 'BEGIN { exit !(f > 24.9 && f < 25.1) }' ||
    fail "spectrum grid ends at $top Hz, expected the 25 Hz Nyquist of 50 Hz states"
echo "ok: spectrum from MCAP peaks at $peak Hz, grid to $top Hz"

"$2" shovel identify --mcap "$3/run.mcap" --input 'voltage_reported[1]' \
    --output 'motor_angle[1]' >"$3/arx_mcap.json"
"$2" shovel identify --csv "$3/run.csv" --input 'voltage_reported[1]' \
    --output 'motor_angle[1]' >"$3/arx_csv.json"
/usr/bin/python3 - "$3/arx_mcap.json" "$3/arx_csv.json" <<'PY' || fail "ARX from MCAP != from CSV"
import json, sys
m, c = (json.load(open(p)) for p in sys.argv[1:3])
assert m["n"] == c["n"], (m["n"], c["n"])
for k in ("a", "b"):
    for x, y, se in zip(m[k], c[k], c[k + "_se"]):
        # the CSV carries 9 significant digits, the recording 17
        assert abs(x - y) <= 1e-3 * se + 1e-12, (k, x, y, se)
print("ok: ARX from MCAP = from CSV:", m["a"], m["b"])
PY
if "$2" shovel identify --mcap "$3/run.mcap" --instance 77 --input 'voltage_reported[1]' \
    --output 'motor_angle[1]' 2>/dev/null; then
    fail "an instance not in the recording must be refused"
fi
[ "$fails" -eq 0 ] || exit 1
echo "shovel_ident_mcap: ok"
