#!/bin/sh
# Benchmark of fe_assemble (K and M, consistent mass) on the seed 002 box
# arm (600 x 100 x 140 mm, 5 mm walls, aluminium) meshed with S4 and S8
# shells at three sizes each, up to about one million DOFs.  Each size runs
# in its own process (bench/bench_assembly) so its peak memory is its own;
# the time is the median of RUNS assemblies.  Reported: DOFs, nonzeros of
# K's upper triangle, median time, time per million element-matrix entries
# (sum over elements of nd^2), the phase split (checks and numbering,
# pattern, element matrices + scatter), and the peak resident memory above
# the model over the bytes of the final K and M.  No peer code assembles
# this model the same way on this machine (CalculiX expands shells into
# bricks and does not time its assembly separately), so the figures stand
# alone.  Other jobs share the machine: the figures are provisional and
# printed with `uptime`.
#
# Usage: bench/assembly.sh [BUILD_DIR] [RUNS]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
runs=${2:-3}
exe=$build/bench/bench_assembly

echo "== machine"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
echo "OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-unset} (assembly uses no BLAS)"
echo "uptime: $(uptime)"
echo
printf "%-4s %6s %9s %10s %8s %9s %8s %8s %8s %9s %9s %7s\n" type h_mm ndof nnzK \
    median_s s/Mentry check_s pattern_s elem_s matr_MB peak_MB ratio
for spec in "S4 5" "S4 2.5" "S4 1.25" "S8 10" "S8 5" "S8 2.5"; do
    set -- $spec
    line=$("$exe" "$1" "$2" "$runs")
    get() { echo "$line" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
    # phase names contain spaces: take the value after each phase's last word
    check=$(echo "$line" | sed -n 's/.*numbering=\([0-9.]*\).*/\1/p')
    pattern=$(echo "$line" | sed -n 's/.*fe pattern=\([0-9.]*\).*/\1/p')
    elem=$(echo "$line" | sed -n 's/.*element matrices=\([0-9.]*\).*/\1/p')
    printf "%-4s %6s %9s %10s %8s %9s %8s %8s %8s %9s %9s %7s\n" "$(get type)" "$(get h_mm)" \
        "$(get ndof)" "$(get nnzK)" "$(get median_s)" "$(get s_per_Mcontrib)" "$check" \
        "$pattern" "$elem" "$(get matrices_MB)" "$(get peak_above_model_MB)" \
        "$(get peak_over_matrices)"
done
echo
echo "uptime: $(uptime)"
