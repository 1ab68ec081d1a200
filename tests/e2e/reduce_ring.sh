#!/bin/sh
# A bearing ring tied to its joint node by an RBE3 (or RBE2) selected as the
# interface instead of the joint node: refused, naming the ring node and
# component, the coupling and the joint node set to use instead.  The named
# DOF is checked against the equations flexcms assemble writes (dofs.txt).
# Usage: reduce_ring.sh FLEXCMS DECK (tests/reduce/data/bar_rbe3.inp: a hex
# bar, end faces FACE_A, FACE_B tied by *DISTRIBUTING COUPLING to the joint
# nodes 1001 (set JA) and 1002 (set JB))
FX=$1
deck=$2
. "$(dirname "$0")/lib.sh"

expect_status 1 "ring FACE_B as interface" "$FX" reduce "$deck" -i JA,FACE_B -n 4 \
    -o "$tmp/b.h5"
expect_in "$tmp/err" "interface 'FACE_B': node [0-9]* U[XYZ] is dependent on a coupling: the RBE3 at node 1002" \
    "message names the ring node, its component and the RBE3"
expect_in "$tmp/err" "select the joint centre node instead: node set 'JB'" "message gives the remedy"
[ -e "$tmp/b.h5" ] && fail "no body file written on the error"
# The named DOF is a ring translation that is no equation of the assembled
# system, on a node that keeps other equations (so it is not unused).
dof=$(sed -n "s/.*'FACE_B': node \([0-9]*\) U\([XYZ]\) is dependent.*/\1 \2/p" "$tmp/err")
node=${dof% *}
comp=$(echo "${dof#* }" | tr XYZ 123)
status 0 "$FX" assemble "$deck" --mtx "$tmp/mtx"
case " 7 14 21 28 35 42 49 56 63 " in *" $node "*) ;; *) fail "node '$node' is not on FACE_B" ;; esac
grep -q "^$node $comp\$" "$tmp/mtx/dofs.txt" && fail "node $node component $comp is an equation"
grep -q "^$node " "$tmp/mtx/dofs.txt" || fail "node $node has no equation at all"

# Components given: the same explanation; --fix in compare too.
expect_status 1 "ring FACE_B:1,2,3" "$FX" reduce "$deck" -i JA,FACE_B:1,2,3 -n 4 -o "$tmp/b.h5"
expect_in "$tmp/err" "the RBE3 at node 1002 makes as many of its ring's translations dependent" \
    "components: the RBE3 explained"
expect_status 1 "--fix FACE_B" "$FX" compare "$deck" -i JA,JB -n 4 --fix FACE_B
expect_in "$tmp/err" "\-\-fix 'FACE_B': node [0-9]* U[XYZ] is dependent on a coupling: the RBE3 at node 1002" \
    "--fix: message"
# The remedy works.
status 0 "$FX" reduce "$deck" -i JA,JB -n 4 -o "$tmp/b.h5"
expect_in "$tmp/out" "12 interface DOFs on 2 nodes" "joint centre nodes as interface"

# Joint nodes made by --joint (ids 1003 and 1004, one above the largest):
# the message names the node set --joint made; RBE2 rings likewise.
sed '/^\*DISTRIBUTING/,+1d' "$deck" >"$tmp/bare.inp"
for kind in rbe3:RBE3 rbe2:RBE2; do
    expect_status 1 "--joint ${kind%:*}" "$FX" reduce "$tmp/bare.inp" --joint A=FACE_A:${kind%:*} \
        --joint B=FACE_B:${kind%:*} -i A,FACE_B -n 4 -o "$tmp/b.h5"
    expect_in "$tmp/err" "node [0-9]* U[XYZ] is dependent on a coupling: the ${kind#*:} at node 1004" \
        "--joint ${kind%:*}: the coupling"
    expect_in "$tmp/err" "select the joint centre node instead: node set 'B'" \
        "--joint ${kind%:*}: the remedy"
done
finish reduce_ring
