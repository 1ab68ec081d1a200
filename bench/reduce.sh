#!/bin/sh
# Craig-Bampton benchmark: flexcms reduce on a link of about 50k, 200k and
# 1M DOFs (shell S4 strip with two RBE2 joint interfaces, 12 DOFs, 30
# fixed-interface modes: target < 60 s and < 8 GiB at 1M), and side by side
# with SciPy (reduce_scipy.py, Debian python3) on the same K and M at about
# 200k DOFs (target >= 3x faster), with both OpenBLAS threading settings.
# Figures are provisional when other work loads the machine (uptime shown).
# Usage: bench/reduce.sh BUILD_DIR [WORK_DIR] [S4|C3D8] [REPEAT]
# (BENCH_SIZES=0,1,2 and BENCH_THREADS=1,2 select sizes and thread counts.)
set -eu
here=$(dirname "$0")
exec /usr/bin/python3 "$here/reduce_bench.py" "$1/tools/flexcms" \
    "${2:-/tmp/flexcms-bench-reduce}" "${3:-S4}" "${4:-3}"
