#!/bin/sh
# reduce's default Sturm count runs while the Cholesky factor of K_ii costs
# at most 3e9 flops (eig certify = -2); above, the output states that rule,
# the factor's flops (those the JSON reports) and what --certify would
# cost, never "up to about 100k DOFs" (an 11k-DOF hex20 cube already costs
# more).  Below, the count runs and proves the modes.
# Usage: certify_rule.sh FLEXCMS GMSH DECK (a small beam with sets CLAMP, TIP)
FX=$1
GMSH=$2
deck=$3
. "$(dirname "$0")/lib.sh"

cat > "$tmp/cube.geo" <<'G'
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Transfinite Curve{:} = 10;
Transfinite Surface{:};
Recombine Surface{:};
Transfinite Volume{1};
Physical Volume("CUBE") = {1};
Mesh.ElementOrder = 2;
Mesh.SecondOrderIncomplete = 1;
G
"$GMSH" -3 "$tmp/cube.geo" -o "$tmp/cube.msh" >"$tmp/gmsh.log" 2>&1 || { fail gmsh; cat "$tmp/gmsh.log"; }
cube="$tmp/cube.msh --section CUBE:solid:E=210e9,nu=0.3,rho=7850 -i 1,2,3 -n 1"
# shellcheck disable=SC2086
status 0 "$FX" reduce $cube -o "$tmp/c.h5" --json
flops=$(/usr/bin/python3 -c 'import json, sys; d = json.load(open(sys.argv[1]))
assert d["checks"]["sturm_missed"] is None, d["checks"]
print("%.2g" % d["factor_flops"])' "$tmp/out") || fail "cube: counted, or no factor_flops"
/usr/bin/python3 -c 'import sys; sys.exit(not float(sys.argv[1]) > 3e9)' "$flops" ||
    fail "the cube's factor costs $flops flops: not above the rule's 3e9, the test tests nothing"
# shellcheck disable=SC2086
status 0 "$FX" reduce $cube -o "$tmp/c.h5"
expect_in "$tmp/out" "not certified: by default the Sturm count runs only while the factor of K_ii costs at most 3e+09 flops, and it costs $flops;" "the rule and the flops"
expect_in "$tmp/out" "--certify counts them (.* up to about [0-9]* s, 2.4x the [0-9.]* s factorization" \
    "the estimated cost of --certify"
# A small model is counted by default and proven.
status 0 "$FX" reduce "$deck" -i CLAMP,TIP -n 3 -o "$tmp/d.h5"
expect_in "$tmp/out" "certified: the Sturm count finds none missed" "small model counted"
# The help states the same rule.
status 0 "$FX" reduce --help
expect_in "$tmp/out" "while the Cholesky factor of K_ii costs at most" "help: the rule"
grep -q "100k" "$tmp/out" && fail "help still says 100k DOFs"
finish certify_rule
