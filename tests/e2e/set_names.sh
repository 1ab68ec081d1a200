#!/bin/sh
# Set names are case-insensitive on the command line as in the decks
# (docs/formats.md): -i a,b, --fix a, --joint NAME=ring and --section
# group name the sets A, B of a deck (stored in upper case) and the
# physical groups of a gmsh mesh (kept as written), and give what the
# exact names give, number for number.
# Usage: set_names.sh FLEXCMS DECK (node sets CLAMP, TIP) GMSH LINK.GEO
# (physical groups LINK, BORE_A, BORE_B)
FX=$1
deck=$2
. "$(dirname "$0")/lib.sh"
msh=$tmp/link.msh
"$3" -3 -setnumber h 0.03 "$4" -o "$msh" >"$tmp/gmsh.log" 2>&1 || { fail gmsh; cat "$tmp/gmsh.log"; }

same() {   # same WHAT ARGS_EXACT -- ARGS_FOLDED: the JSON stdout agrees
    what=$1; shift
    a=""; while [ "$1" != -- ]; do a="$a $1"; shift; done; shift
    # shellcheck disable=SC2086
    status 0 "$FX" $a
    sed 's/"timings_s":{[^}]*}//; s/"peak_rss_bytes":[0-9]*//; s/"body":"[^"]*"//' \
        "$tmp/out" > "$tmp/exact"
    status 0 "$FX" "$@"
    sed 's/"timings_s":{[^}]*}//; s/"peak_rss_bytes":[0-9]*//; s/"body":"[^"]*"//' \
        "$tmp/out" > "$tmp/folded"
    cmp -s "$tmp/exact" "$tmp/folded" || { fail "$what: lower-case names differ"; \
        diff "$tmp/exact" "$tmp/folded" | head -5; }
}
same "reduce -i" reduce --json "$deck" -i CLAMP,TIP -n 3 -o "$tmp/a.h5" -- \
    reduce --json "$deck" -i clamp,Tip -n 3 -o "$tmp/b.h5"
same "modes --fix" modes --json "$deck" --fix CLAMP -n 3 -- modes --json "$deck" --fix clamp -n 3
same "compare" compare --json "$deck" -i CLAMP,TIP --fix CLAMP -n 3 -- \
    compare --json "$deck" -i clamp,tip --fix Clamp -n 3
s=solid:E=210e9,nu=0.3,rho=7850
same "msh --joint, --section" \
    reduce --json "$msh" --section LINK:$s --joint A=BORE_A --joint B=BORE_B -i A,B -n 2 \
        -o "$tmp/c.h5" -- \
    reduce --json "$msh" --section link:$s --joint A=bore_a --joint B=Bore_B -i a,b -n 2 \
        -o "$tmp/d.h5"
# A name that is no set in any case is still refused, naming the sets.
status 1 "$FX" reduce "$deck" -i clamp,nosuch -n 3 -o "$tmp/e.h5"
expect_in "$tmp/err" "'nosuch' is neither a node set" "unknown set"
finish set_names
