#!/bin/sh
# flexcms assemble on the command line: outputs, exit codes, one-line errors
# naming file and line, and no output left behind by a failure.
# Usage: e2e_assemble.sh FLEXCMS DATA_DIR
FX=$1
DATA=$2
. "$(dirname "$0")/../e2e/lib.sh"

"$FX" assemble --mtx "$tmp/ok" --vtu "$tmp/ok.vtu" "$DATA/truss2d.inp" >"$tmp/out" 2>&1 ||
    fail "assemble of truss2d.inp"
for f in ok/K.mtx ok/M.mtx ok/dofs.txt ok.vtu; do
    [ -s "$tmp/$f" ] || fail "missing $f"
done
grep -q "7 DOFs" "$tmp/out" || fail "summary: $(cat "$tmp/out")"

printf '*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n*ELEMENT, TYPE=T3D2\n1, 1, 3\n' >"$tmp/bad.inp"
"$FX" assemble --mtx "$tmp/bad" --vtu "$tmp/bad.vtu" "$tmp/bad.inp" >"$tmp/out" 2>"$tmp/err"
[ $? -eq 1 ] || fail "bad deck: exit status is not 1"
grep -q "bad.inp:5: malformed input: element 1: node 3 is not defined" "$tmp/err" ||
    fail "bad deck message: $(cat "$tmp/err")"
[ "$(wc -l <"$tmp/err")" -eq 1 ] || fail "error is not one line: $(cat "$tmp/err")"
[ ! -e "$tmp/bad/K.mtx" ] && [ ! -e "$tmp/bad.vtu" ] || fail "output left by a failure"
ls "$tmp" | grep -q tmp && fail "temporary files left: $(ls "$tmp")"

"$FX" assemble --lumped=diagonal "$DATA/truss2d.inp" 2>/dev/null
[ $? -eq 2 ] || fail "--lumped=diagonal is not a usage error"
"$FX" assemble --lumped --json "$DATA/truss2d.inp" >"$tmp/out" || fail "--lumped"
grep -q '"mass_matrix":"HRZ lumped"' "$tmp/out" || fail "--lumped json: $(cat "$tmp/out")"
finish e2e_assemble
