#!/bin/sh
# Frequencies of the seed 002 IRb6 upper-arm box (S8 shells, clamped-free)
# against Euler-Bernoulli (the seed's 321 / 417 Hz), a Timoshenko beam of
# the same section and CalculiX's values (docs/theory.md section 6), on four
# meshes up to 52k DOF (dense LAPACK below 3000 DOF, eig_solve above),
# single-threaded BLAS.  Timings are provisional
# (shared machine, see uptime).
#
# Usage: bench/irb6.sh [BUILD_DIR]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
echo "uptime: $(uptime)"
for mesh in "6 1 2" "12 2 3" "30 5 7" "60 10 14"; do
    echo
    OPENBLAS_NUM_THREADS=1 "$build/bench/bench_irb6" $mesh
done
