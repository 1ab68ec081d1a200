#!/bin/sh
# flexcms stability end to end on the seed 001 four-bar (flexible coupler,
# 2 % modal damping): stable at its 308.44 rpm (the first coupler mode's
# multipliers, |mu| = 0.3085 ~ exp(-zeta w_1 T)), the band 4500-5000 rpm
# unstable (test dyn_stability checks the multipliers against the
# transient's growth), JSON one document, CSV, SVG; --help, usage errors
# (exit 2), a drive that is not a constant speed and a mechanism without
# elastic coordinates (exit 1, one line).
# Usage: stability_e2e.sh FLEXCMS DATA_DIR
FX=$1
DATA=$2
. "$(dirname "$0")/../e2e/lib.sh"
cp "$DATA/studies/seed001/fourbar.yaml" "$DATA/studies/seed001/coupler.h5" \
   "$DATA/studies/seed001/coupler.inp" "$tmp/"

status 0 "$FX" stability "$tmp/fourbar.yaml"
expect_in "$tmp/out" "stable at every speed" "the study's speed"
expect_in "$tmp/out" "308.44 " "the study's speed in the table"
status 0 "$FX" stability --json --sweep rpm=4000:5500:4 --csv "$tmp/chart.csv" \
    --svg "$tmp/chart.svg" "$tmp/fourbar.yaml"
/usr/bin/python3 - "$tmp/out" "$tmp/chart.csv" <<'PY' || fails=$((fails + 1))
import csv, json, sys
j = json.load(open(sys.argv[1]))
assert j["joint"] == "A1" and j["states"] == 16, j
sp = j["speeds"]
assert [s["rpm"] for s in sp] == [4000, 4500, 5000, 5500], [s["rpm"] for s in sp]
assert [s["stable"] for s in sp] == [True, False, False, True], sp
assert j["unstable_rpm"] == [[4500, 5000]], j["unstable_rpm"]
for s in sp:
    m = [complex(a, b) for a, b in zip(s["multipliers_re"], s["multipliers_im"])]
    assert len(m) == 16 and abs(max(abs(z) for z in m) - s["max_abs_multiplier"]) < 1e-12, s
    assert s["residual"] <= 1e-8 and s["newton_iterations"] >= 1, s
assert 1.15 < sp[1]["max_abs_multiplier"] < 1.25, sp[1]
z = sp[1]["largest_multiplier"]
assert z[0] < -1.15 and z[1] == 0, z      # at -1: a period doubling
lm = sp[1]["largest_mode"]                # the coupler's first bending mode
assert lm["body"] == "coupler" and lm["mode"] == 1 and abs(lm["hz"] - 48.115) < 1e-3, lm
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == 4 and [r["stable"] for r in rows] == ["1", "0", "0", "1"], rows
assert rows[1]["body"] == "coupler" and rows[1]["mode"] == "1", rows
assert abs(float(rows[1]["max_abs_multiplier"]) - sp[1]["max_abs_multiplier"]) < 1e-9, rows
PY
expect_in "$tmp/chart.svg" "<svg" "stability chart"
expect_in "$tmp/chart.svg" "crank speed" "stability chart axis"
status 0 "$FX" stability --sweep rpm=4000:5500:4 "$tmp/fourbar.yaml"
expect_in "$tmp/out" "unstable from 4500 to 5000 rpm: largest |mu| 1.208[0-9]* at 4500 rpm, in coupler mode 1 (48.11[0-9]* Hz)" \
    "band in the text"

# help, usage errors, bad input
status 0 "$FX" stability --help
expect_in "$tmp/out" "Usage: flexcms stability" "help"
status 2 "$FX" stability
for bad in rpm=5000:4000:3 rpm=0:4000:3 rpm=1:2:1 rpm=1:2 rad/s=1:2:3 rpm=1:2:3x rpm=1:x:3; do
    status 2 "$FX" stability --sweep "$bad" "$tmp/fourbar.yaml"
    expect_in "$tmp/err" "expected rpm=A:B:N" "--sweep $bad refused"
done
status 2 "$FX" stability --speeds 4000:5500 "$tmp/fourbar.yaml"
status 2 "$FX" stability --rho-inf 2 "$tmp/fourbar.yaml"
status 1 "$FX" stability "$tmp/missing.yaml"
sed 's/{joint: A1, rpm: 308.44}/{joint: A1, motion: "3*t^2"}/' "$tmp/fourbar.yaml" > "$tmp/accel.yaml"
status 1 "$FX" stability -q "$tmp/accel.yaml"
expect_in "$tmp/err" "not a constant speed" "accelerating crank"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "accelerating: error is not one line: $(cat "$tmp/err")"
cat > "$tmp/rigid.yaml" <<'YAML'
title: "rigid crank at 60 rpm"
ground:
  points: {O: [0, 0]}
bodies:
  - {name: rod, type: rigid, mass: 2.0, com: [0.35, 0], inertia: 0.08,
     position: [0, 0], angle: 0, points: {O: [0, 0]}}
joints:
  - {name: pivot, type: revolute, points: [ground.O, rod.O], angle: 0}
drivers:
  - {joint: pivot, rpm: 60}
analysis: {type: transient, t_end: 1, step: 1.0e-3}
YAML
status 1 "$FX" stability "$tmp/rigid.yaml"
expect_in "$tmp/err" "no elastic coordinates" "rigid mechanism"
finish stability_e2e
