#!/bin/sh
# The one plotter (src/base/fx_plot.c) rendered by rsvg-convert with its
# real font metrics (py/svg_inside.py): hostile, very long and many labels
# (test_base_plot's files) and simulate's plot of a study whose joint is
# named with markup all draw inside their canvas, and the markup stays text
# (an unescaped name makes the SVG malformed: rsvg-convert refuses it).
# Usage: plot_inside.sh FLEXCMS TEST_BASE_PLOT PYTHON RSVG_CONVERT
FX=$1
PLOT=$2
PY=$3
RSVG=$4
. "$(dirname "$0")/lib.sh"
here=$(dirname "$0")

mkdir "$tmp/plots"
"$PLOT" "$tmp/plots" >/dev/null 2>"$tmp/err" || { fail "test_base_plot"; cat "$tmp/err"; }
cat > "$tmp/pend.yaml" <<'YAML'
title: "[x](javascript:alert(1)) <script>alert(2)</script>"
gravity: [0, -9.81]
ground:
  points: {O: [0, 0]}
bodies:
  - {name: bar, type: rigid, mass: 1, com: [0.5, 0], inertia: 0.1, position: [0, 0],
     angle: 0, points: {O: [0, 0], E: [1, 0]}}
joints:
  - {name: "X<script>alert(1)</script>&'\"", type: revolute, points: [ground.O, bar.O]}
analysis: {type: transient, t_end: 0.05, step: 1.0e-3}
outputs:
  channels: ["angle X<script>alert(1)</script>&'\"", position bar.E]
  plot: ["X<script>alert(1)</script>&'\".angle", bar.E.y]
YAML
status 0 "$FX" simulate -q "$tmp/pend.yaml" -o "$tmp/sim"
grep -q "<script" "$tmp/sim/plot.svg" && fail "simulate's plot.svg holds raw markup"
expect_in "$tmp/sim/plot.svg" "X&lt;script&gt;alert(1)&lt;/script&gt;&amp;&#39;&quot;.angle (rad)" \
    "the joint's name as text"
"$PY" "$here/../py/svg_inside.py" "$RSVG" "$tmp/plots/hostile.svg" "$tmp/plots/long.svg" \
    "$tmp/plots/history.svg" "$tmp/sim/plot.svg" || fail "plots drawn outside their size"
finish plot_inside
