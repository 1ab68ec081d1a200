#!/bin/sh
# One rule for what a MODEL names (fe_system_load, docs/formats.md "What a
# MODEL is"), in every command that takes one: the same planar beam as a
# deck, a folder from assemble --mtx, a prefix, CalculiX .sti/.mas/.dof
# (by MODEL and by --K with the siblings defaulted) and Abaqus
# NAME_STIF1.mtx/NAME_MASS1.mtx (either file of a pair as MODEL) gives the same modes (the matrices are
# written with 17 digits: the same numbers), the same reduced body and the
# same comparison; options that only a mesh takes are refused for matrices.
# Usage: model_sources.sh FLEXCMS DECK (a planar beam, node sets CLAMP = 1,
# TIP = 21)
FX=$1
deck=$2
. "$(dirname "$0")/lib.sh"

status 0 "$FX" assemble -q "$deck" --mtx "$tmp/dir"
# CalculiX: "row column value" upper triangle, "node.component" per equation
for m in K M; do
    ext=sti; [ $m = M ] && ext=mas
    awk '/^%/ { next } !h { h = 1; next } { printf "%d %d %s\n", $2, $1, $3 }' \
        "$tmp/dir/$m.mtx" > "$tmp/job.$ext"
done
awk '/^#/ { next } { print $1 "." $2 }' "$tmp/dir/dofs.txt" > "$tmp/job.dof"
# Abaqus coordinate text: "node, dof, node, dof, value" from the DOF map
for m in K M; do
    name=STIF1; [ $m = M ] && name=MASS1
    awk 'FNR == NR { if ($1 !~ /^#/) { n++; nd[n] = $1; c[n] = $2 } next }
         /^%/ { next } !h { h = 1; next }
         { printf "%d, %d, %d, %d, %s\n", nd[$1], c[$1], nd[$2], c[$2], $3 }' \
        "$tmp/dir/dofs.txt" "$tmp/dir/$m.mtx" > "$tmp/abq_$name.mtx"
done
cp "$tmp/dir/K.mtx" "$tmp/p_K.mtx"
cp "$tmp/dir/M.mtx" "$tmp/p_M.mtx"
cp "$tmp/dir/dofs.txt" "$tmp/p_dofs.txt"

freqs() {  # freqs WHAT ARGS...: the JSON frequencies of flexcms modes
    what=$1; shift
    expect_status 0 "modes $what" "$FX" modes --json -n 6 "$@"
    sed 's/.*"frequencies_hz":\[\([^]]*\)\].*/\1/' "$tmp/out"
}
ref=$(freqs deck "$deck")
[ -n "$ref" ] || fail "no frequencies from the deck"
for src in "$tmp/dir" "$tmp/p" "$tmp/p_K.mtx" "$tmp/job.sti" "$tmp/job.mas" \
           "$tmp/dir/M.mtx" "$tmp/p_M.mtx" "$tmp/abq_MASS1.mtx" \
           "--K $tmp/job.sti" "--K $tmp/p_K.mtx" "--K $tmp/abq_STIF1.mtx" "$tmp/abq_STIF1.mtx" \
           "--K $tmp/job.sti --M $tmp/job.mas --dofs $tmp/job.dof"; do
    # shellcheck disable=SC2086
    got=$(freqs "$src" $src)
    /usr/bin/python3 -c 'import sys
a = [float(x) for x in sys.argv[1].split(",")]; b = [float(x) for x in sys.argv[2].split(",")]
sys.exit(not (len(a) == len(b) == 6 and all(abs(x - y) <= 1e-9 * max(abs(y), 1) for x, y in zip(a, b))))' \
        "$got" "$ref" || fail "modes $src: $got, deck $ref"
done

# reduce and compare take the same sources (the interface by node ids).
status 0 "$FX" reduce --json "$deck" -i CLAMP,TIP -n 3 -o "$tmp/deck.h5"
mass=$(sed 's/.*"mass":\([^,]*\),.*/\1/' "$tmp/out")
status 0 "$FX" compare --json "$deck" -i CLAMP,TIP -n 3 --fix CLAMP
cref=$(sed 's/.*"reduced_hz":\[\([^]]*\)\].*/\1/' "$tmp/out")
for src in "$tmp/dir" "$tmp/job.sti" "$tmp/job.mas" "$tmp/abq_STIF1.mtx" "$tmp/abq_MASS1.mtx" \
           "$tmp/p" "$tmp/p_M.mtx"; do
    status 0 "$FX" reduce --json "$src" -i 1,21 -n 3 -o "$tmp/m.h5"
    got=$(sed 's/.*"mass":\([^,]*\),.*/\1/' "$tmp/out")
    [ "$got" = "$mass" ] || fail "reduce $src: mass $got, deck $mass"
    status 0 "$FX" compare --json "$src" -i 1,21 -n 3 --fix 1
    got=$(sed 's/.*"reduced_hz":\[\([^]]*\)\].*/\1/' "$tmp/out")
    [ "$got" = "$cref" ] || fail "compare $src: $got, deck $cref"
done
status 0 "$FX" reduce -q "$tmp/job.sti" --geometry "$deck" -i 1,21 -n 3 -o "$tmp/g.h5"

# Mesh options with matrices, matrix options with a mesh: usage errors.
status 2 "$FX" modes --fix CLAMP "$tmp/job.sti"
status 2 "$FX" modes --lumped "$tmp/dir"
status 2 "$FX" reduce "$tmp/job.sti" --joint A=CLAMP -i 1,21 -n 0 -o "$tmp/x.h5"
status 2 "$FX" compare "$tmp/abq_STIF1.mtx" --section X:solid:E=1,nu=0.3 -i 1,21 -n 1
status 2 "$FX" modes --M "$tmp/job.mas"
status 2 "$FX" modes --K "$tmp/job.sti" "$deck"
status 1 "$FX" modes --K "$deck" --M "$tmp/job.mas"
expect_in "$tmp/err" "goes with a stiffness matrix" "M with a deck"
# Matrices the reducer cannot place: no DOF map, no mass file.
rm "$tmp/p_dofs.txt"
status 0 "$FX" modes -n 2 "$tmp/p"
status 1 "$FX" reduce "$tmp/p" -i 1,21 -n 0 -o "$tmp/x.h5"
expect_in "$tmp/err" "no DOF map" "reduce without a DOF map"
[ ! -e "$tmp/x.h5" ] || fail "a refused reduction wrote its output"
cp "$tmp/p_K.mtx" "$tmp/lone.mtx"
status 1 "$FX" modes "$tmp/lone.mtx"
expect_in "$tmp/err" "no mass matrix beside" "K without M"
status 1 "$FX" modes "$tmp/nothing"
expect_in "$tmp/err" "no such model" "no such model"
finish model_sources
