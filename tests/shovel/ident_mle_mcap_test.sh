#!/bin/sh
# ident_mle_mcap_test.sh RECORD_DRIVE_RUN FIELDSIM_MODEL WORKDIR — the
# output-error (MLE) fit of `shovel identify --mle` from a recording made by
# the engine's recorder (record_drive_run.c: the shovel's hoist drive on a
# bench with its constants moved off the model's, a random-step voltage,
# white noise of known sigma on speed and current, states at 100 Hz):
#   - every true coefficient (a22, a23, a32, a33, b3) lies inside the fit's
#     reported 95 % interval, and within 4 standard errors (the run is
#     deterministic, so a pass is not luck of one draw; the 4-se bound is the
#     one that would hold for most draws);
#   - the intervals are informative (se < 5 % of the value) and exclude the
#     consistent set's own a22, a23, a33 (the bench's J, Ra, b moved them by
#     4-20 %; a32 = k2/La and b3 = 1/La do not move), so the fit found the
#     bench's drive, not the set it may start near;
#   - the residual sigmas are the noise's own (5 %).
set -eu
mkdir -p "$3"
rm -f "$3"/drive.*
"$1" "$3/drive.mcap" "$3/drive.truth.json"
"$2" shovel identify --mle --mcap "$3/drive.mcap" --voltage voltage \
    --speed speed_measured --current current_measured --drive hoist >"$3/drive.fit.json"
/usr/bin/python3 - "$3/drive.truth.json" "$3/drive.fit.json" <<'PY'
import json, sys
truth, fit = (json.load(open(p)) for p in sys.argv[1:3])
names = ["a22", "a23", "a32", "a33", "b3"]
bad = []
for k, name in enumerate(names):
    t, x, se = truth["theta"][k], fit["theta"][k], fit["se"][k]
    lo, hi = fit["ci95"][k]
    print(f"{name}: true {t:.6g}, fit {x:.6g} +- {se:.3g} (95 % [{lo:.6g}, {hi:.6g}]), "
          f"off by {(x - t) / se:+.2f} se")
    if not (lo <= t <= hi):
        bad.append(f"{name} true {t} outside the reported 95 % interval [{lo}, {hi}]")
    if not abs(x - t) < 4 * se:
        bad.append(f"{name} off by more than 4 se")
    u = truth["unmoved"][k]
    if abs(u - t) > 0.01 * abs(t) and lo <= u <= hi:
        bad.append(f"{name}: the unmoved coefficient {u} is inside the interval too")
    if not se < 0.05 * abs(t):
        bad.append(f"{name} se {se} not below 5 % of {t}")
for key in ("sigma_w", "sigma_i"):
    if not abs(fit[key] - truth[key]) < 0.05 * truth[key]:
        bad.append(f"{key} {fit[key]} against the noise's {truth[key]}")
if bad:
    print("FAIL:", *bad, sep="\n  ")
    sys.exit(1)
print("shovel_ident_mle_mcap: ok")
PY
