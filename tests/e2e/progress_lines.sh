#!/bin/sh
# Where stderr is not a terminal, every phase that takes at least
# FX_PROGRESS_MIN seconds (default 1) gets one line "flexcms: PHASE: T s"
# on stderr; -q silences them; stdout (the JSON document) is untouched.
# Usage: progress_lines.sh FLEXCMS DECK (a beam with sets CLAMP, TIP)
FX=$1
deck=$2
. "$(dirname "$0")/lib.sh"

status 0 env FX_PROGRESS_MIN=0 "$FX" reduce --json "$deck" -i CLAMP,TIP -n 3 -o "$tmp/a.h5"
for phase in read assembly eigensolve write; do
    grep -q "^flexcms: $phase: [0-9.]* s$" "$tmp/err" || { fail "no line for $phase"; cat "$tmp/err"; }
done
/usr/bin/python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$tmp/out" ||
    fail "stdout is not one JSON document with the phase lines on"
status 0 env FX_PROGRESS_MIN=0 "$FX" reduce -q "$deck" -i CLAMP,TIP -n 3 -o "$tmp/a.h5"
[ -s "$tmp/err" ] && { fail "-q leaves phase lines"; cat "$tmp/err"; }
# The default threshold: this 63-DOF beam has no phase of a second.
status 0 "$FX" reduce "$deck" -i CLAMP,TIP -n 3 -o "$tmp/a.h5"
grep -q "^flexcms: [a-z ]*: [0-9.]* s$" "$tmp/err" && { fail "sub-second phases reported"; cat "$tmp/err"; }
finish progress_lines
