#!/bin/sh
# flexcms info and export on a body written by body_dump: output, JSON,
# Matrix Market files that flexcms inspect reads back, one-line errors.
# Usage: e2e_body.sh FLEXCMS BODY_DUMP
FX=$1
DUMP=$2
. "$(dirname "$0")/../e2e/lib.sh"

"$DUMP" "$tmp/b.h5" "$tmp/values.txt" || fail "body_dump"
"$FX" info "$tmp/b.h5" > "$tmp/out" 2>"$tmp/err" || fail "info exit $?"
expect_in "$tmp/out" "6 DOFs = 6 interface + 0 modes" "info sizes"
expect_in "$tmp/out" "mass 0.942" "info mass (rho A L = 7850 * 1e-4 * 1.2)"
"$FX" info --json "$tmp/b.h5" > "$tmp/out" || fail "info --json"
expect_in "$tmp/out" '"nb":6' "json nb"
expect_in "$tmp/out" '"components":\[1,2,6\]' "json components"
/usr/bin/python3 -c "import json,sys; d=json.load(open('$tmp/out')); sys.exit(0 if d['checks']['mass_rel'] < 1e-12 else 1)" ||
    fail "json is not valid or the mass check is off"

"$FX" export "$tmp/b.h5" --mtx "$tmp/mtx" > "$tmp/out" || fail "export"
for f in K M Ct Cr J first_moment freq_hz interface_xyz T_recovery; do
    [ -s "$tmp/mtx/$f.mtx" ] || fail "export did not write $f.mtx"
done
[ "$(grep -vc '^#' "$tmp/mtx/interface_dofs.txt")" -eq 6 ] || fail "interface_dofs.txt lines"
"$FX" inspect "$tmp/mtx/K.mtx" > "$tmp/out" || fail "inspect of exported K"
expect_in "$tmp/out" "6 x 6" "exported K shape"
"$FX" export "$tmp/b.h5" > /dev/null 2>&1; [ $? -eq 2 ] || fail "export without --mtx: exit 2"

# Bad bodies: exit 1, one line naming the file.
printf 'not a body\n' > "$tmp/bad.h5"
"$FX" info "$tmp/bad.h5" > /dev/null 2>"$tmp/err"; [ $? -eq 1 ] || fail "info of a bad file: exit 1"
expect_in "$tmp/err" "bad.h5" "error names the file"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "error is not one line"
"$FX" export "$tmp/bad.h5" --mtx "$tmp/x" > /dev/null 2>&1; [ $? -eq 1 ] || fail "export of a bad file: exit 1"
[ ! -e "$tmp/x" ] || fail "export of a bad file created its folder"
finish e2e_body
