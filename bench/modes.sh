#!/bin/sh
# flexcms modes against CalculiX *FREQUENCY and SciPy eigsh on the seed 002
# upper-arm box (600 mm, 100 x 140 mm, 5 mm wall, aluminium, clamped at one
# end, S8R / S8 shells), first 20 modes, at about 50k, 200k (and, with
# BENCH_1M=1, 1M) DOFs.  flexcms and SciPy solve the same K and M
# (flexcms's own S8 shell assembly, written with 'flexcms assemble --mtx');
# CalculiX solves its own (it expands S8R into C3D20R bricks).
#
# Usage: bench/modes.sh BUILD_DIR [RUNS]   (prints a table; raw JSON in $OUT)
# Env: BENCH_1M=1 adds the 1M-DOF model (h = 2.23 mm; one run of each),
#      BENCH_SIZES="10 5" overrides the element sizes (mm),
#      BENCH_THREADS="1 2" the OpenBLAS/OpenMP thread counts tried,
#      BENCH_1M_PEERS=1 runs SciPy and CalculiX at 1M DOFs too (slow),
#      BENCH_PEER_THREADS="1" runs the peers only at these thread counts.
set -eu
BUILD=${1:?usage: modes.sh BUILD_DIR [RUNS]}
RUNS=${2:-3}
FX=$BUILD/tools/flexcms
HERE=$(cd "$(dirname "$0")" && pwd)
OUT=${OUT:-$(mktemp -d /tmp/flexcms-bench-modes.XXXXXX)}
mkdir -p "$OUT"
SIZES=${BENCH_SIZES:-"10 5"}
[ "${BENCH_1M:-0}" = 1 ] && SIZES="$SIZES 2.23"
THREADS=${BENCH_THREADS:-"1 2"}
PY=/usr/bin/python3
NEV=20

echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)," \
     "$(free -g | awk '/Mem:/ {print $2}') GiB"
echo "# $(uname -sr); ccx $(ccx -v 2>/dev/null | grep -o '2\.[0-9]*' | head -1);" \
     "scipy $($PY -c 'import scipy; print(scipy.__version__)'); output in $OUT"
echo "# uptime before: $(uptime)"

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# timed NAME CMD...: runs CMD with /usr/bin/time, appends "wall_s maxrss_kib" to $OUT/NAME.t
timed() {
    name=$1; shift
    /usr/bin/time -f "%e %M" -o "$OUT/$name.last" "$@" > "$OUT/$name.out" 2> "$OUT/$name.err"
    cat "$OUT/$name.last" >> "$OUT/$name.t"
}
col() { awk -v c="$2" '{print $c}' "$OUT/$1.t" | median; }

for h in $SIZES; do
    tag=h$h
    $PY "$HERE/box_deck.py" "$h" "$OUT/$tag.inp" > "$OUT/$tag.deck.txt"
    "$FX" assemble -q "$OUT/$tag.inp" --mtx "$OUT/$tag" > /dev/null 2>&1
    n=$(grep -v -m1 '^%' "$OUT/$tag/K.mtx" | awk '{print $1}')
    runs=$RUNS peers0=1
    [ "$h" = 2.23 ] && runs=1 && peers0=${BENCH_1M_PEERS:-0}
    for t in $THREADS; do
        export OPENBLAS_NUM_THREADS=$t OMP_NUM_THREADS=$t
        peers=$peers0
        case " ${BENCH_PEER_THREADS:-$THREADS} " in *" $t "*) ;; *) peers=0 ;; esac
        i=0
        while [ $i -lt "$runs" ]; do
            i=$((i + 1))
            timed "fx.$tag.t$t" "$FX" modes -q --json -n $NEV --no-certify "$OUT/$tag.inp"
            cp "$OUT/fx.$tag.t$t.out" "$OUT/fx.$tag.t$t.$i.json"
            [ "$peers" = 1 ] || continue
            timed "py.$tag.t$t" $PY "$HERE/scipy_eigsh.py" "$OUT/$tag" $NEV
            cp "$OUT/py.$tag.t$t.out" "$OUT/py.$tag.t$t.$i.json"
            (cd "$OUT" && timed "ccx.$tag.t$t" ccx -i "$tag")
        done
        # The certified run (Sturm count: MUMPS LDL' where built with it), once.
        timed "fxc.$tag.t$t" "$FX" modes -q --json -n $NEV --certify "$OUT/$tag.inp"
        fx=$(col "fx.$tag.t$t" 1)
        if [ "$peers" = 1 ]; then
            py=$(col "py.$tag.t$t" 1); cx=$(col "ccx.$tag.t$t" 1)
            pysolve=$(for f in "$OUT"/py.$tag.t$t.*.json; do
                $PY -c 'import json,sys; print(json.load(open(sys.argv[1]))["solve_s"])' "$f"; done | median)
        else
            touch "$OUT/py.$tag.t$t.t" "$OUT/ccx.$tag.t$t.t"
            py=nan cx=nan pysolve=nan
        fi
        split=$($PY - "$OUT" "$tag" "$t" <<'PYEOF'
import glob, json, statistics, sys
out, tag, t = sys.argv[1:]
runs = [json.load(open(f)) for f in sorted(glob.glob("%s/fx.%s.t%s.*.json" % (out, tag, t)))]
def med(k): return statistics.median(r["timings_s"].get(k, 0.0) for r in runs)
asm = med("read") + med("fe check and numbering") + med("fe pattern") + med("fe element matrices")
it = med("lanczos") - med("solve")
print("assembly %.2f ordering %.2f factor %.2f solves %.2f (%d) other-iter %.2f resid+RR %.2f f1 %.3f f20 %.3f flops %.3g"
      % (asm, med("ordering"), med("factorization"), med("solve"), runs[0]["solves"], it,
         med("residuals") + med("rayleigh-ritz (K, M)"), runs[0]["frequencies_hz"][0],
         runs[0]["frequencies_hz"][-1], runs[0]["factor_flops"]))
PYEOF
)
        cert=$($PY -c 'import json,sys; r=json.load(open(sys.argv[1])); print("certified=%s (%s) sturm=%s/%s sturm_s=%.2f factor_s=%.2f" % (r["certified"], r.get("certification"), r.get("sturm_count"), r.get("sturm_expected"), r["timings_s"].get("sturm count", 0), r["timings_s"].get("factorization", 0)))' "$OUT/fxc.$tag.t$t.out")
        echo "h=$h mm n=$n threads=$t runs=$runs: flexcms $fx s ($(col "fx.$tag.t$t" 2) KiB), scipy $py s (eigsh $pysolve s; $(col "py.$tag.t$t" 2) KiB), ccx $cx s ($(col "ccx.$tag.t$t" 2) KiB)"
        echo "   ratios: scipy/flexcms $(echo "$py $fx" | awk '{printf "%.2f", $1 / $2}'), eigsh-only/flexcms $(echo "$pysolve $fx" | awk '{printf "%.2f", $1 / $2}'), ccx/flexcms $(echo "$cx $fx" | awk '{printf "%.2f", $1 / $2}')"
        echo "   flexcms split: $split"
        echo "   flexcms --certify: $cert"
        [ "$peers" = 1 ] && echo "   ccx f1..f3: $(awk '/E I G E N V A L U E/ {f = 1} f && NF == 5 && $1 ~ /^[0-9]+$/ {print $4}' "$OUT/$tag.dat" | head -3 | tr '\n' ' ')"
        echo "   uptime: $(uptime)"
    done
done
