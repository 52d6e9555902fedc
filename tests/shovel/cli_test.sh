#!/bin/sh
# Black-box tests of `fieldsim-model shovel`: results against the documented
# reference values (thesis Ch. 4, docs/models.md S4 D4, docs/models.md S11 S1, F-cases through a dig) and bad
# input against the CLI contract (one line on stderr naming the problem, exit 2).
# usage: cli_test.sh /path/to/fieldsim-model
set -u
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }

expect_bad() {
    desc=$1 pat=$2
    shift 2
    "$@" >"$T/out" 2>"$T/err" <"$T/stdin"
    rc=$?
    lines=$(wc -l <"$T/err")
    if [ "$rc" -ne 2 ]; then fail "$desc: exit $rc, expected 2"; return; fi
    if [ "$lines" -ne 1 ]; then fail "$desc: $lines stderr lines, expected 1"; cat "$T/err"; return; fi
    if ! grep -q -- "$pat" "$T/err"; then fail "$desc: stderr lacks '$pat': $(cat "$T/err")"; return; fi
    ok "$desc -> $(cat "$T/err")"
}

close() {
    awk -v g="$1" -v w="$2" -v t="$3" 'BEGIN { d = g - w; if (d < 0) d = -d; s = w < 0 ? -w : w;
        if (s < 1) s = 1; exit !(d <= t * s) }'
}
: >"$T/stdin"

# --- dispatch and bad input -------------------------------------------------
"$BIN" shovel --help >/dev/null 2>&1 || fail "shovel --help"
expect_bad "unknown verb" "unknown verb" "$BIN" shovel fly
# cycle: two autopilot cycles, each dumping the full bucket (10 000 kg, S10)
n=$("$BIN" shovel cycle --cycles 2 | grep -c "payload 10000 kg dumped")
[ "$n" -eq 2 ] && ok "shovel cycle: 2 cycles dumped" || fail "shovel cycle: $n of 2 cycles dumped"
expect_bad "unknown option" "unknown option" "$BIN" shovel simulate --frobnicate
expect_bad "unknown parameter" "unknown shovel parameter" "$BIN" shovel simulate --set warp=3
expect_bad "bad enumeration" "unknown value" "$BIN" shovel bench --motors magic
expect_bad "range check" "d4" "$BIN" shovel simulate --set d4_max=0.5
expect_bad "bad dt" "dt" "$BIN" shovel simulate --dt 0.5
echo '{"q": [0, 1]}' >"$T/stdin"
expect_bad "short q" "3 numbers" "$BIN" shovel inverse-dynamics
echo '{"q": [0, 1, 5], "warp": 1}' >"$T/stdin"
expect_bad "unknown member" "warp" "$BIN" shovel inverse-dynamics
echo '{"q": [0, 1' >"$T/stdin"
expect_bad "malformed JSON" "malformed" "$BIN" shovel inverse-dynamics
echo '{"commands": [{"t": 0, "axis": [1, 2]}]}' >"$T/scen.json"
: >"$T/stdin"
expect_bad "bad scenario command" "commands\[0\]" "$BIN" shovel simulate --scenario "$T/scen.json"

# --- inverse dynamics: D4 with the thesis-literal body (thesis Ch. 4, docs/models.md S4) -----------------
echo '{"q": [0, -0.43633231299858238, 6], "F5": [-713775.16, 92089.9]}' |
    "$BIN" shovel inverse-dynamics --set handle_cm=moving --set thesis_inertia=1 \
        --set thesis_boom_cm=1 >"$T/id.json" || fail "inverse-dynamics D4"
t3=$(sed 's/.*"tau": \[[^,]*, \([^,]*\),.*/\1/' "$T/id.json")
f4=$(sed 's/.*"tau": \[[^,]*, [^,]*, \([^]]*\)\].*/\1/' "$T/id.json")
if close "$t3" 5043244 1e-3 && close "$f4" -639785 1e-3; then ok "D4 tau3 $t3 f4 $f4"; else
    fail "D4: tau3 $t3 f4 $f4, expected 5043244 -639785"; fi

# --- S1 through a scenario: full swing stick → θ̇1 = r1·108.85 ----------------
echo '{"duration": 8, "rate": 10, "commands": [{"t": 0, "axis": [1, 0, 0]}]}' >"$T/s1.json"
"$BIN" shovel simulate --scenario "$T/s1.json" --fields qd -o "$T/s1.csv" 2>/dev/null ||
    fail "simulate S1"
w=$(tail -1 "$T/s1.csv" | cut -d, -f2)
if close "$w" 0.28467 2e-2; then ok "S1 swing rate $w rad/s"; else fail "S1: $w, expected 0.2847"; fi

# --- autopilot: the bucket fills, CSV at the chosen rate ------------------------
"$BIN" shovel simulate -T 30 --rate 10 --fields payload,phase -o "$T/ap.csv" 2>"$T/ap.err" ||
    fail "simulate autopilot"
rows=$(($(wc -l <"$T/ap.csv") - 1))
[ "$rows" -eq 301 ] && ok "301 rows at 10 Hz over 30 s" || fail "rows $rows, expected 301"
head -1 "$T/ap.csv" | grep -q '^t \[s\],payload \[kg\],phase \[1\]$' && ok "CSV header with units" || fail "header $(head -1 "$T/ap.csv")"
maxpay=$(awk -F, 'NR > 1 && $2 > m { m = $2 } END { print m + 0 }' "$T/ap.csv")
close "$maxpay" 10000 1e-9 && ok "autopilot filled the bucket ($maxpay kg)" || fail "payload $maxpay"

# --- URDF export, checked in MuJoCo ---------------------------------------------
"$BIN" shovel export-urdf --check -o "$T/shovel.urdf" 2>"$T/urdf.err" && ok "$(cat "$T/urdf.err")" ||
    fail "export-urdf --check: $(cat "$T/urdf.err")"
n=$(grep -c 'type="\(continuous\|revolute\|prismatic\)"' "$T/shovel.urdf")
[ "$n" -eq 3 ] && ok "3 moving joints" || fail "$n moving joints"

# --- bench runs (figures are not asserted) ----------------------------------------
"$BIN" shovel bench --steps 200 --repeats 1 --no-mujoco >"$T/bench.txt" 2>&1 &&
    grep -q "state" "$T/bench.txt" && ok "bench" || fail "bench: $(cat "$T/bench.txt")"
"$BIN" shovel bench --steps 50 --repeats 1 --no-mujoco --config 2 >"$T/bench1.txt" 2>&1 &&
    [ "$(grep -c "^joystick,\|^autopilot," "$T/bench1.txt")" -eq 1 ] &&
    grep -q "^autopilot, digging" "$T/bench1.txt" && ok "bench --config 2: one row" ||
    fail "bench --config: $(cat "$T/bench1.txt")"
expect_bad "bench config out of range" "config" "$BIN" shovel bench --config 5

# --- identify: a noiseless y(k) = 0.5 y(k-1) + 2 u(k-1) is recovered exactly -------
awk 'BEGIN { srand(7); y = 0; print "t,u,y"; for (k = 0; k < 500; k++) {
        u = (rand() < 0.5) ? -1 : 1; printf "%.2f,%d,%.15g\n", k * 0.01, u, y; y = 0.5 * y + 2 * u } }' \
    >"$T/arx.csv"
out=$("$BIN" shovel identify --csv "$T/arx.csv" --input u --output y --na 1 --nb 1 --nk 1) ||
    fail "identify: $out"
a=$(echo "$out" | sed 's/.*"a": \[\([^]]*\)\].*/\1/')
b=$(echo "$out" | sed 's/.*"b": \[\([^]]*\)\].*/\1/')
awk -v a="$a" -v b="$b" 'BEGIN { exit !((a + 0.5)^2 < 1e-18 && (b - 2)^2 < 1e-18) }' &&
    ok "identify recovers a1 = -0.5, b1 = 2" || fail "identify: a=$a b=$b"

"$BIN" shovel identify --mle --csv "$T/arx.csv" --speed y >/dev/null 2>"$T/err.txt" &&
    fail "identify --mle without columns accepted" || grep -q 'needs --csv, --voltage' "$T/err.txt" &&
    ok "identify --mle refuses missing columns" || fail "identify --mle: $(cat "$T/err.txt")"

# --- spectrum: a 12 Hz sinusoid peaks at 12 Hz ------------------------------------
awk 'BEGIN { print "t,x"; for (k = 0; k < 2000; k++) printf "%.2f,%.12g\n", k * 0.01, sin(2 * 3.141592653589793 * 12 * k * 0.01) }' \
    >"$T/sine.csv"
"$BIN" shovel spectrum --csv "$T/sine.csv" --column x --lag 100 >"$T/spec.csv" || fail "spectrum"
peak=$(tail -n +2 "$T/spec.csv" | sort -t, -k3 -g | tail -1 | cut -d, -f1)
awk -v f="$peak" 'BEGIN { exit !(f > 11.9 && f < 12.1) }' && ok "spectrum peak at $peak Hz" ||
    fail "spectrum peak at $peak Hz"
"$BIN" shovel spectrum --csv "$T/sine.csv" --column nope >/dev/null 2>"$T/err.txt" &&
    fail "spectrum: unknown column accepted" || grep -q 'no column "nope"' "$T/err.txt" &&
    ok "spectrum refuses an unknown column" || fail "spectrum: $(cat "$T/err.txt")"

[ "$fails" -eq 0 ] && echo "all shovel CLI tests passed" || echo "$fails shovel CLI test(s) failed"
exit $((fails != 0))
