#!/bin/sh
# The command line's conventions: help, version, exit codes, one-line errors.
# Usage: cli_basics.sh FLEXCMS DATA_DIR
FX=$1
DATA=$2
. "$(dirname "$0")/lib.sh"


expect_status 0 "--help" "$FX" --help
expect_in "$tmp/out" "Usage: flexcms COMMAND" "--help"
commands=$(sed -n 's/^  \([a-z][a-z-]*\)  .*/\1/p' "$tmp/out")
[ -n "$commands" ] || { echo "FAIL: no commands listed"; fails=$((fails + 1)); }
for c in $commands; do
    expect_status 0 "$c --help" "$FX" "$c" --help
    expect_in "$tmp/out" "Usage: flexcms $c" "$c --help"
    expect_status 2 "$c with an unknown option" "$FX" "$c" --no-such-option
    expect_in "$tmp/err" "Try 'flexcms $c --help'" "$c unknown option hint"
done
expect_status 0 "--version" "$FX" --version
expect_in "$tmp/out" "^flexcms [0-9]" "--version"
expect_status 2 "no command" "$FX"
expect_status 2 "unknown command" "$FX" frobnicate
expect_in "$tmp/err" "unknown command 'frobnicate'" "unknown command message"
expect_status 2 "unknown global option" "$FX" --frobnicate
expect_status 2 "inspect without a file" "$FX" inspect

# Bad input: exit 1, one line naming the file and line.
printf '%%%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1.0\n1 x 2\n' > "$tmp/bad.mtx"
expect_status 1 "inspect of a bad file" "$FX" inspect "$tmp/bad.mtx"
expect_in "$tmp/err" "bad.mtx:4: malformed input" "error names file and line"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || { echo "FAIL: error is not one line"; fails=$((fails + 1)); }

# The bundled example: a clamped bar stiffness is positive definite.
expect_status 0 "inspect bundled bar" "$FX" inspect "$DATA/examples/bar10_K.mtx"
expect_in "$tmp/out" "positive definite" "bar is SPD"
expect_status 0 "inspect --json" "$FX" inspect --json "$DATA/examples/bar10_K.mtx"
expect_in "$tmp/out" '"positive_definite":true' "json output"

finish cli_basics
