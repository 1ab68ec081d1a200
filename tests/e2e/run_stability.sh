#!/bin/sh
# The stability stage of flexcms run (issue 22: the stability chart in the
# run report, the unstable speed ranges marked): the seed 001 four-bar
# (flexible coupler, 8 modes, 2 % modal damping) at 4000, 4500, 5000 and
# 5500 rpm.  tests/dyn/test_dyn_stability.c checks the 4500 rpm multiplier
# against a transient's growth; here the stage gives the same band as the
# command, 4500 to 5000 rpm, its largest multiplier 1.2083 real and
# negative (a period doubling), in the coupler's first mode (48.12 Hz
# unloaded), the chart in report.md and report.html.
# stability without simulate is refused with its line.
# Usage: run_stability.sh FLEXCMS DATA_DIR
FX=$1
DATA=$2
. "$(dirname "$0")/lib.sh"
cp "$DATA/studies/seed001/fourbar.yaml" "$DATA/studies/seed001/coupler.h5" \
   "$DATA/studies/seed001/coupler.inp" "$tmp/"
cat > "$tmp/p.yaml" <<'YAML'
title: stability of the seed 001 four-bar
model:
  mesh: coupler.inp
simulate:
  study: fourbar.yaml
  args: [--t-end, "0.01"]
stability:
  sweep: "rpm=4000:5500:4"
YAML
status 0 "$FX" run -q "$tmp/p.yaml" -o "$tmp/o"
for f in stability.csv stability.svg .run/stability.json; do
    [ -s "$tmp/o/$f" ] || fail "no $f"
done
md=$tmp/o/report.md
expect_in "$md" "^## Stability" "the report's section"
expect_in "$md" "joint \`A1\`.*4 speeds, 16 elastic states" "what was swept"
expect_in "$md" "^| 4500 | 5000 | 1\.208[0-9]* | 4500 | at -1 (period doubling.* | coupler mode 1 (48\.12 Hz unloaded) |\$" \
    "the unstable band"
[ "$(grep -c '^| [0-9.]* | [0-9.]* | [0-9.]* | [0-9.]* |' "$md")" -eq 1 ] ||
    fail "not exactly one unstable band in the report"
expect_in "$md" '!\[stability chart\](stability.svg)' "the chart in the report"
grep -q "crank speed" "$tmp/o/report.html" || fail "report.html does not draw the chart"
# stability without simulate is refused with the line
printf 'title: t\nmodel: {mesh: coupler.inp}\nstability: {sweep: "rpm=1:2:2"}\n' > "$tmp/bad.yaml"
status 1 "$FX" run -q "$tmp/bad.yaml" -o "$tmp/b"
expect_in "$tmp/err" "bad.yaml:3:.*stability needs the 'simulate' stage" "no simulate refused"
printf 'title: t\nmodel: {mesh: coupler.inp}\nsimulate: {study: fourbar.yaml}\nstability: {args: [-v]}\n' \
    > "$tmp/bad2.yaml"
status 1 "$FX" run -q "$tmp/bad2.yaml" -o "$tmp/b2"
expect_in "$tmp/err" "bad2.yaml:4:.*'sweep' (rpm=A:B:N) is required" "no sweep refused"
finish run_stability
