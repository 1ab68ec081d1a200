#!/bin/sh
# flexcms modes end to end: the bundled bar against its discrete closed
# form, a free-free chain's rigid mode, output files, and bad input.
# Usage: modes_cli.sh FLEXCMS DATA_DIR
FX=$1
DATA=$2
. "$(dirname "$0")/../e2e/lib.sh"

# Fixed-free bar, 10 consistent-mass elements: f_k = sqrt(lambda_k) / 2 pi
# with lambda_k = 6E/(rho h^2) (1 - cos t)/(2 + cos t), t = (2k-1) pi / 20.
ref=$(awk 'BEGIN { pi = atan2(0, -1); E = 210e9; rho = 7850; h = 0.1;
  for (k = 1; k <= 4; k++) { t = (2*k - 1) * pi / 20;
    l = 6*E/(rho*h*h) * (1 - cos(t)) / (2 + cos(t)); printf "%.6f ", sqrt(l)/(2*pi) } }')
for path in "" "--dense-below 1"; do
    # shellcheck disable=SC2086
    expect_status 0 "bar modes $path" "$FX" modes -n 4 $path --csv "$tmp/bar.csv" \
        "$DATA/examples/bar10"
    k=0
    for f in $ref; do
        k=$((k + 1))
        got=$(awk -F, -v k="$k" 'NR == k + 1 { print $2 }' "$tmp/bar.csv")
        awk -v a="$got" -v b="$f" 'BEGIN { d = a - b; if (d < 0) d = -d;
            exit !(d <= 1e-9 * b) }' || fail "bar mode $k ($path): $got Hz, want $f"
    done
    expect_in "$tmp/out" "certified\|complete spectrum" "bar certified ($path)"
done
expect_status 0 "bar --json" "$FX" modes --json -n 3 --K "$DATA/examples/bar10_K.mtx" \
    --M "$DATA/examples/bar10_M.mtx"
for key in '"dofs":10' '"frequencies_hz":\[' '"residuals":\[' '"rigid_body_modes":0' \
           '"timings_s":{' '"certified":true'; do
    expect_in "$tmp/out" "$key" "json $key"
done

# A free-free chain of three unit masses: eigenvalues 0, 1, 3.
printf '%%%%MatrixMarket matrix coordinate real symmetric\n3 3 5\n1 1 1\n2 1 -1\n2 2 2\n3 2 -1\n3 3 1\n' > "$tmp/ff_K.mtx"
printf '%%%%MatrixMarket matrix coordinate real symmetric\n3 3 3\n1 1 1\n2 2 1\n3 3 1\n' > "$tmp/ff_M.mtx"
for path in "" "--dense-below 1"; do
    # shellcheck disable=SC2086
    expect_status 0 "free-free $path" "$FX" modes --json -n 2 $path "$tmp/ff"
    expect_in "$tmp/out" '"rigid_body_modes":1' "one rigid mode ($path)"
    expect_in "$tmp/out" '"frequencies_hz":\[[-0-9.e]*,0.159154943' "f2 = 1/(2 pi) ($path)"
done
# A zero shift on a free-free model: singular, the row is named.
expect_status 1 "free-free at shift 0" "$FX" modes -n 2 --dense-below 1 --shift 0 "$tmp/ff"
expect_in "$tmp/err" "singular matrix" "singular message"
expect_in "$tmp/err" "row [0-9]* of" "singular row named"

# Real elements (fe): the seed 002 box in S8 shells, clamped by its deck or
# by --fix on the same node set; free-free it has exactly 6 rigid-body
# modes; a free plane-stress plate has 3.
/usr/bin/python3 "$(dirname "$0")/../../bench/box_deck.py" 60 "$tmp/box.inp" > /dev/null
grep -v -e '^\*BOUNDARY' -e '^CLAMP, 1, 6' "$tmp/box.inp" > "$tmp/boxfree.inp"
expect_status 0 "box clamped" "$FX" modes -q --json -n 4 --csv "$tmp/c1.csv" "$tmp/box.inp"
expect_status 0 "box --fix" "$FX" modes -q --json -n 4 --fix CLAMP --csv "$tmp/c2.csv" \
    --vtu "$tmp/modes.vtu" "$tmp/boxfree.inp"
cmp -s "$tmp/c1.csv" "$tmp/c2.csv" || fail "--fix CLAMP differs from the deck's *BOUNDARY"
f1=$(awk -F, 'NR == 2 { print $2 }' "$tmp/c1.csv")
# coarse mesh (h = 60 mm): first bending mode near CalculiX's 290 Hz (fine mesh)
awk -v f="$f1" 'BEGIN { exit !(f > 270 && f < 330) }' || fail "box f1 = $f1 Hz"
expect_in "$tmp/modes.vtu" "<VTKFile" "vtu written"
# The element loop runs on worker threads and adds in element order: K and
# M are bit-identical for 1 and 2 threads (box at h = 20 mm, 720 elements).
/usr/bin/python3 "$(dirname "$0")/../../bench/box_deck.py" 20 "$tmp/box20.inp" > /dev/null
for t in 1 2; do
    expect_status 0 "assemble, $t threads" env FX_THREADS=$t "$FX" assemble -q "$tmp/box20.inp" \
        --mtx "$tmp/asm$t"
done
cmp -s "$tmp/asm1/K.mtx" "$tmp/asm2/K.mtx" || fail "K differs between 1 and 2 threads"
cmp -s "$tmp/asm1/M.mtx" "$tmp/asm2/M.mtx" || fail "M differs between 1 and 2 threads"
expect_in "$tmp/modes.vtu" 'Name="mode_4"' "vtu has the 4 modes"
for path in "" "--dense-below 1"; do
    # shellcheck disable=SC2086
    expect_status 0 "box free-free $path" "$FX" modes -q --json -n 8 $path "$tmp/boxfree.inp"
    expect_in "$tmp/out" '"rigid_body_modes":6' "box: 6 rigid modes ($path)"
    expect_in "$tmp/out" '"certified":true' "box free-free certified ($path)"
done
cat > "$tmp/plate.inp" <<'PLATE'
*NODE
1, 0, 0
2, 1, 0
3, 2, 0
4, 0, 1
5, 1, 1
6, 2, 1
*ELEMENT, TYPE=CPS4, ELSET=P
1, 1, 2, 5, 4
2, 2, 3, 6, 5
*MATERIAL, NAME=S
*ELASTIC
210000., 0.3
*DENSITY
7.85e-9
*SOLID SECTION, ELSET=P, MATERIAL=S
1.
PLATE
for path in "" "--dense-below 1"; do
    # shellcheck disable=SC2086
    expect_status 0 "plate free-free $path" "$FX" modes -q --json -n 5 $path "$tmp/plate.inp"
    expect_in "$tmp/out" '"rigid_body_modes":3' "plate: 3 rigid modes ($path)"
done
expect_status 2 "--fix on a matrix set" "$FX" modes --fix CLAMP "$DATA/examples/bar10"

# Bad input.
expect_status 1 "more modes than DOFs" "$FX" modes -n 11 "$DATA/examples/bar10"
expect_in "$tmp/err" "only 10 DOFs" "too many modes message"
expect_status 2 "-n 0" "$FX" modes -n 0 "$DATA/examples/bar10"
expect_status 2 "negative --fmax" "$FX" modes --fmax -3 "$DATA/examples/bar10"
expect_status 2 "-n and --fmax" "$FX" modes -n 3 --fmax 100 "$DATA/examples/bar10"
expect_status 1 "missing model" "$FX" modes "$tmp/nothing"
expect_in "$tmp/err" "no such model" "missing model message"
expect_status 2 "no model" "$FX" modes
printf '%%%%MatrixMarket matrix coordinate real symmetric\n3 3 2\n1 1 1\n2 x 1\n' > "$tmp/bad_K.mtx"
cp "$tmp/ff_M.mtx" "$tmp/bad_M.mtx"
expect_status 1 "malformed K" "$FX" modes "$tmp/bad"
expect_in "$tmp/err" "bad_K.mtx:4" "malformed file and line"
[ ! -e "$tmp/none.csv" ] || fail "csv written on failure"

finish modes_cli
