# Shared helpers of the shell end-to-end tests.  Source it first, use fail,
# expect_in, expect_status (or status), and end the script with finish NAME.
# Commands run by expect_status leave their output in $tmp/out and $tmp/err.
fails=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
expect_in() {       # expect_in FILE TEXT WHAT
    grep -q -- "$2" "$1" || { fail "$3: '$2' not in:"; cat "$1"; }
}
expect_status() {   # expect_status WANT WHAT CMD...
    want=$1; what=$2; shift 2
    "$@" >"$tmp/out" 2>"$tmp/err"
    got=$?
    [ "$got" = "$want" ] || { fail "$what: exit $got, want $want"; cat "$tmp/err"; }
}
status() {          # status WANT CMD...
    want_=$1; shift
    expect_status "$want_" "$*" "$@"
}
finish() { echo "$1: $fails failed"; [ "$fails" -eq 0 ]; }
