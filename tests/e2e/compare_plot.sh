#!/bin/sh
# flexcms compare --plot: the legend and the axis labels lie inside the SVG
# for few and many modes (the legend wraps into rows above the frame), as
# rendered by rsvg-convert with its real font metrics (py/svg_inside.py).
# Usage: compare_plot.sh FLEXCMS PYTHON RSVG_CONVERT DECK
FX=$1
PY=$2
RSVG=$3
deck=$4
. "$(dirname "$0")/lib.sh"
here=$(dirname "$0")

status 0 "$FX" compare "$deck" -i CLAMP,TIP -n 4 --fix CLAMP -k 3 --sweep 0,2,4 \
    --plot "$tmp/few.svg"
status 0 "$FX" compare "$deck" -i CLAMP,TIP -n 30 --fix CLAMP -k 30 --sweep 1,5,10,30 \
    --plot "$tmp/many.svg"
"$PY" "$here/../py/svg_inside.py" "$RSVG" "$tmp/few.svg" "$tmp/many.svg" ||
    fail "plots drawn outside their size"
# one curve per elastic mode, one legend label each
for f in few:3 many:30; do
    n=$(grep -c "<polyline" "$tmp/${f%:*}.svg")
    [ "$n" = "${f#*:}" ] || fail "${f%:*}.svg: $n curves, want ${f#*:}"
    n=$(grep -c ">mode [0-9]* (" "$tmp/${f%:*}.svg")
    [ "$n" = "${f#*:}" ] || fail "${f%:*}.svg: $n legend labels, want ${f#*:}"
done
finish compare_plot
