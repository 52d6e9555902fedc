#!/bin/sh
# Black-box tests of `fieldsim-model forwarder`: results against the documented
# reference values (docs/models.md F7) and bad input against the CLI contract
# (one line on stderr naming the problem, exit status 2).
# usage: cli_test.sh /path/to/fieldsim-model
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

# expect_bad DESCRIPTION PATTERN CMD... : exit 2, exactly one stderr line matching PATTERN
expect_bad() {
    desc=$1 pat=$2
    shift 2
    "$@" >"$T/out" 2>"$T/err"
    rc=$?
    lines=$(wc -l <"$T/err")
    if [ "$rc" -ne 2 ]; then fail "$desc: exit $rc, expected 2"; return; fi
    if [ "$lines" -ne 1 ]; then fail "$desc: $lines stderr lines, expected 1"; cat "$T/err"; return; fi
    if ! grep -q -- "$pat" "$T/err"; then fail "$desc: stderr lacks '$pat': $(cat "$T/err")"; return; fi
    ok "$desc -> $(cat "$T/err")"
}

# close GOT WANT RELTOL : |got - want| <= tol * max(|want|, 1)
close() {
    awk -v g="$1" -v w="$2" -v t="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; s = w < 0 ? -w : w;
        if (s < 1) s = 1; exit !(d <= t * s) }'
}

# --- dispatch ---------------------------------------------------------------
"$BIN" forwarder --help >/dev/null 2>&1 || fail "forwarder --help"
expect_bad "unknown verb" "unknown verb" "$BIN" forwarder fly
expect_bad "unknown variant" "variant" "$BIN" forwarder demo --variant 7dof
expect_bad "unknown option" "unknown option" "$BIN" forwarder profile --frobnicate
expect_bad "out-of-range parameter" "outside" "$BIN" forwarder demo --set p_supply=1
expect_bad "unknown parameter" "unknown forwarder parameter" "$BIN" forwarder demo --set warp=3
expect_bad "non-finite parameter" "finite" "$BIN" forwarder demo --set g=nan
expect_bad "non-numeric option" "not a number" "$BIN" forwarder bench --dt fast

# --- inverse-dynamics: R3 (8-dof faithful), R3b (5-dof), R3c (3-dof) ----------
echo '{"q": [-0.1, 0.01, 0.02, 0.3, 0.2, -1.2, -0.5, 0.4], "qd": [0.05, -0.02, 0.03, 0.3, -0.2, 0.4, 0.5, -0.6], "qdd": [0.5, 0.1, -0.2, 0.2, -0.3, 0.4, -1.0, 0.7]}' >"$T/r3.jsonl"
"$BIN" forwarder inverse-dynamics --variant 8dof --base-mode faithful <"$T/r3.jsonl" >"$T/r3.out" ||
    fail "inverse-dynamics 8dof"
# forwarder_reference.out, "R3 ne 8dof thesis-base"
want="213704.613509 66876.1783501 -137682.3423361 33605.8036208 133696.7568668 38432.0754965 696.0714266 17683.3215879"
got=$(tr -d '{}[]",:a-z' <"$T/r3.out")
i=0
for w in $want; do
    i=$((i + 1))
    g=$(echo "$got" | awk -v i="$i" '{ print $i }')
    close "$g" "$w" 1e-8 || fail "R3 tau[$i] = $g, expected $w"
done
ok "inverse-dynamics R3 (8-dof faithful)"
echo '{"q": [0.3, 0.2, -1.2, -0.5, 0.4], "qd": [0.3, -0.2, 0.4, 0.5, -0.6], "qdd": [0.2, -0.3, 0.4, -1.0, 0.7]}' |
    "$BIN" forwarder inverse-dynamics --variant 5dof >"$T/r3b.out" || fail "inverse-dynamics 5dof"
got=$(tr -d '{}[]",:a-z' <"$T/r3b.out")
i=0
for w in 31677.92654 110654.36043 28765.13486 -909.12490 15898.59288; do
    i=$((i + 1))
    g=$(echo "$got" | awk -v i="$i" '{ print $i }')
    close "$g" "$w" 1e-8 || fail "R3b tau[$i] = $g, expected $w"
done
ok "inverse-dynamics R3b (5-dof)"
echo '{"q": [0.3, 0.2, -1.2], "qd": [0.3, -0.2, 0.4], "qdd": [0.2, -0.3, 0.4], "load": 1500}' |
    "$BIN" forwarder inverse-dynamics --variant 3dof --set tilt_roll=0.3490658503988659 >"$T/r3c.out" ||
    fail "inverse-dynamics 3dof"
got=$(tr -d '{}[]",:a-z' <"$T/r3c.out")
i=0
for w in 63444.82184 109145.10166 35735.57155; do
    i=$((i + 1))
    g=$(echo "$got" | awk -v i="$i" '{ print $i }')
    close "$g" "$w" 1e-8 || fail "R3c tau[$i] = $g, expected $w"
done
ok "inverse-dynamics R3c (3-dof, 1500 kg, rolled 20 deg)"
expect_bad "malformed JSON line" "malformed" sh -c "echo '{\"q\": [1, 2' | \"$BIN\" forwarder inverse-dynamics --variant 3dof"
expect_bad "wrong length" "q must have 8" sh -c "echo '{\"q\": [1, 2, 3]}' | \"$BIN\" forwarder inverse-dynamics --variant 8dof"
expect_bad "non-finite number" "line 1" sh -c "echo '{\"q\": [1e999, 0, 0]}' | \"$BIN\" forwarder inverse-dynamics --variant 3dof"
expect_bad "string for a number" "not a number" sh -c "echo '{\"q\": [\"x\", 0, 0]}' | \"$BIN\" forwarder inverse-dynamics --variant 3dof"
expect_bad "negative load" "load" sh -c "echo '{\"q\": [0, 0, 0], \"load\": -5}' | \"$BIN\" forwarder inverse-dynamics --variant 3dof"

# --- profile: 1201 samples of thesis Sec. 5.2–5.3, docs/models.md F5, peak tip speed 2.315 m/s (R5) -------------
"$BIN" forwarder profile --case loaded >"$T/prof.csv" 2>"$T/prof.txt" || fail "profile"
rows=$(($(wc -l <"$T/prof.csv") - 1))
[ "$rows" -eq 1201 ] || fail "profile rows = $rows, expected 1201"
vmax=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "v_tip") c = i; next }
    { if ($c > m) m = $c } END { print m }' "$T/prof.csv")
close "$vmax" 2.315 2.2e-4 || fail "profile peak v_tip = $vmax, expected 2.315"
# Σ power column equals the sum of the three joint powers on every row
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) h[$i] = i; next }
    { d = $h["P_total"] - $h["P_sw"] - $h["P_b"] - $h["P_s"]; if (d < 0) d = -d;
      if (d > 1e-6 * (1 + ($h["P_total"] < 0 ? -$h["P_total"] : $h["P_total"]))) bad++ }
    END { exit bad > 0 }' "$T/prof.csv" || fail "profile: P_total != sum of joint powers"
ok "profile CSV ($rows rows, peak tip speed $vmax m/s)"
printf '{"kind": "cubic", "tf": 10, "level": "piston", "start": [0, 1.4, 1.5], "end": [1.0, 2.2, 2.4]}' >"$T/traj.json"
"$BIN" forwarder profile --traj "$T/traj.json" --samples 11 >"$T/p2.csv" 2>/dev/null || fail "profile --traj"
[ "$(wc -l <"$T/p2.csv")" -eq 12 ] || fail "profile --traj --samples 11: wrong row count"
printf '{"kind": "quintic", "end": [0, 2.6, 2.4]}' >"$T/bad.json"
expect_bad "trajectory beyond the stroke" "boom end" "$BIN" forwarder profile --traj "$T/bad.json"
printf '{"kind": "septic"}' >"$T/bad2.json"
expect_bad "unknown trajectory kind" "kind" "$BIN" forwarder profile --traj "$T/bad2.json"

# --- size-valves: T17 verdict; R5b margin at 207 bar with check valves ---------
"$BIN" forwarder size-valves >"$T/sv.txt" || fail "size-valves"
grep -q "^verdict: adequate" "$T/sv.txt" || fail "size-valves: default verdict not adequate (T17)"
"$BIN" forwarder size-valves --case loaded --p-op-bar 207 --check-valves 1 >"$T/sv207.txt" ||
    fail "size-valves 207 bar"
m=$(awk '$1 == "boom" && $2 == "min" { print $4 }' "$T/sv207.txt")
close "$m" 14.8 0.0034 || fail "size-valves boom margin at 207 bar = $m, expected 14.8 (R5b)"
"$BIN" forwarder size-valves --case loaded --valve-c 8 >"$T/svbad.txt" || fail "size-valves small valve"
grep -q "^verdict: INADEQUATE" "$T/svbad.txt" || fail "size-valves: a half-size valve passes"
ok "size-valves (boom margin at 207 bar: $m L/min)"
# Over the 5-dof machine: peak boom flow Q = A v, A = (2 pi/4 0.15^2 - pi/4 0.09^2)/2,
# v = 15/8 * (2.21 - 1.38) m / 12 s (the quintic's peak): 112.75 L/min (5 %: PD tracking).
"$BIN" forwarder size-valves --variant 5dof --case loaded >"$T/sv5.txt" || fail "size-valves 5dof"
grep -q "^verdict: adequate" "$T/sv5.txt" || fail "size-valves 5dof: verdict not adequate"
m=$(awk '/max \|Q\|/ { print $7; exit }' "$T/sv5.txt")
close "$m" 112.75 0.05 || fail "size-valves 5dof: peak boom flow $m L/min, expected A v = 112.75"
ok "size-valves --variant 5dof (peak boom flow $m L/min)"
expect_bad "size-valves over a missing recording" "no-such.mcap" \
    "$BIN" forwarder size-valves --mcap "$T/no-such.mcap"
expect_bad "size-valves -o over a machine run" "3-dof profile" \
    "$BIN" forwarder size-valves --variant 8dof -o "$T/x.csv"

# --- export-urdf, checked by MuJoCo -------------------------------------------
"$BIN" forwarder export-urdf --variant 5dof --check -o "$T/f.urdf" 2>"$T/urdf.txt" ||
    fail "export-urdf --check: $(cat "$T/urdf.txt")"
grep -q '<robot name="feric_forwarder_5dof">' "$T/f.urdf" || fail "export-urdf: no robot element"
[ "$(grep -c '<inertial>' "$T/f.urdf")" -eq 5 ] || fail "export-urdf: expected 5 inertial blocks"
"$BIN" forwarder export-urdf --variant 8dof >/dev/null 2>"$T/u8.txt" || fail "export-urdf 8dof"
grep -q "compliant" "$T/u8.txt" || fail "export-urdf 8dof: no note about the compliant base"
"$BIN" forwarder export-urdf --variant 8dof --moving-base --check >"$T/m8.urdf" 2>"$T/m8.txt" ||
    fail "export-urdf --moving-base --check: $(cat "$T/m8.txt")"
[ "$(grep -c '<joint ' "$T/m8.urdf")" -eq 8 ] || fail "export-urdf --moving-base: expected 8 joints"
ok "export-urdf ($(cat "$T/urdf.txt"); $(cat "$T/m8.txt"))"

# --- simulate: the 5-dof set-point run reproduces R6's q(20 s) ------------------
# The thesis's scenario: Table 6.2's q0, no ground under the crane.
echo '{"params": {"variant": "5dof", "control": "setpoint", "limits": 0, "tool_contact": 0,
       "integrator": "full",
       "q0[1]": 0, "q0[2]": 0, "q0[3]": -1.5707963267948966, "q0_pin_hanging": 0},
       "duration": 20, "dt": 0.01, "rate": 10}' |
    "$BIN" forwarder simulate --scenario - --fields q >"$T/sim.csv" || fail "simulate"
last=$(tail -n 1 "$T/sim.csv")
i=1
for w in 9.9999951 -10.003152 -10.006825 -70.115509; do
    i=$((i + 1))
    g=$(echo "$last" | awk -F, -v i="$i" '{ printf "%.9f", $i * 180 / 3.141592653589793 }')
    close "$g" "$w" 1e-6 || fail "simulate R6 q[$((i - 2))](20 s) = $g deg, expected $w"
done
[ "$(echo "$last" | cut -d, -f1)" = "20.000000" ] || fail "simulate: last row is not t = 20"
ok "simulate 5-dof set-point run (R6 final angles)"
echo '{"commands": [{"t": 0, "warp": 1}]}' >"$T/s1.json"
expect_bad "unknown command field" "warp" "$BIN" forwarder simulate --scenario "$T/s1.json"
echo '{"commands": [{"t": 1, "axis": [0, 0, 0]}, {"t": 0.5}]}' >"$T/s2.json"
expect_bad "command times decreasing" "decrease" "$BIN" forwarder simulate --scenario "$T/s2.json"
echo '{"dt": 1}' >"$T/s3.json"
expect_bad "step out of range" "dt" "$BIN" forwarder simulate --scenario "$T/s3.json"
echo '{"params": {"variant": "8dof"' >"$T/s4.json"
expect_bad "malformed scenario" "malformed" "$BIN" forwarder simulate --scenario "$T/s4.json"
expect_bad "unknown observation field" "unknown forwarder observation field" "$BIN" forwarder simulate -T 0.1 --fields q,bogus

# --- demo and bench ---------------------------------------------------------------
"$BIN" forwarder demo -T 2 >"$T/demo.txt" || fail "demo"
grep -q "final" "$T/demo.txt" || fail "demo: no summary"
"$BIN" forwarder bench --steps 100 --repeats 1 >"$T/bench.txt" || fail "bench"
st=$(awk '$1 == "sizeof:" { print $3 }' "$T/bench.txt")
[ -n "$st" ] && [ "$st" -lt 4096 ] || fail "bench: state size '$st' not under 4 KiB"
# six variant and mode rows with the full integrator, three 8-dof rows each with the held,
# the midstep and the linear one
[ "$(grep -c '^[358]dof\|^6dof' "$T/bench.txt")" -eq 15 ] || fail "bench: expected 15 rows"
[ "$(grep -c '^8dof .* held ' "$T/bench.txt")" -eq 3 ] || fail "bench: expected 3 held rows"
[ "$(grep -c '^8dof .* midstep ' "$T/bench.txt")" -eq 3 ] || fail "bench: expected 3 midstep rows"
[ "$(grep -c '^8dof .* linear ' "$T/bench.txt")" -eq 3 ] || fail "bench: expected 3 linear rows"
ok "demo and bench (state $st B)"

# --- terrain from a file: a CSV ramp rising 0.5 m per 10 m cell toward +y rolls the
#     machine by about atan(0.05) (its own arm adds a little) ---------------------------
printf '0,0,0\n0.5,0.5,0.5\n1,1,1\n' >"$T/ramp.csv"
roll=$("$BIN" forwarder simulate -T 0.1 --terrain "$T/ramp.csv" --set terrain_cell=10 \
    --set place_x=10 --set place_y=10 --fields base | tail -1 | cut -d, -f3)
awk -v r="$roll" 'BEGIN { exit !(r > 0.045 && r < 0.06) }' && ok "terrain file: roll $roll" ||
    fail "terrain file: roll $roll, expected ~atan(0.05)"
expect_bad "terrain file missing" "No such file" "$BIN" forwarder demo --terrain "$T/none.csv"

# --- bogie: equal gauge readings are the home pose (Eq. 2.15-2.17) ----------------
out=$("$BIN" forwarder bogie --d1 0.25 --d2 0.25) || fail "bogie"
echo "$out" | grep -q '"d": 0.25,' && echo "$out" | grep -q '"theta": 0,' &&
    echo "$out" | grep -q '"phi1": 0,' || fail "bogie home pose: $out"
expect_bad "bogie without readings" "required" "$BIN" forwarder bogie --d1 0.3
expect_bad "bogie impossible readings" "no consistent" "$BIN" forwarder bogie --d1 3 --d2 0.01
ok "bogie verb"

[ "$fails" -eq 0 ] && echo "all CLI checks passed" || echo "$fails CLI check(s) failed"
exit $((fails > 0))
