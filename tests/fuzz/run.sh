#!/bin/sh
# Builds the libFuzzer targets with clang (address and undefined-behaviour
# sanitizers, coverage for libFuzzer) and runs each from the seed corpus:
#   tests/fuzz/run.sh smoke [BUILD_DIR]     the test suite's gate
#   tests/fuzz/run.sh SECONDS [BUILD_DIR]   explore, SECONDS per target
# The smoke run is reproducible: seed 1 and a fixed number of executions
# per target, so it passes or fails the same way on every machine for a
# given tree, and a crash it reports is one this tree makes on those
# inputs.  Exploring (a random seed, for a time) finds new faults; it
# belongs to a campaign, not to a gate a commit must pass.
# FUZZ_TARGETS="mtx body" picks targets; FUZZ_RUNS=1000000 runs each that
# many times instead (docs/formats.md: the long campaign).
# The library is built once with meson in BUILD_DIR (default build-fuzz),
# so later runs only relink.  New inputs go to BUILD_DIR/corpus (the
# checked-in seed corpus is not modified), crashes to BUILD_DIR/crash_*.
# Exit status 0 when no target crashed.
set -eu
src=$(cd "$(dirname "$0")/../.." && pwd)
mode=${1:-smoke}
out=${2:-$src/build-fuzz}
case $out in /*) ;; *) out=$(pwd)/$out ;; esac
san="-fsanitize=address,undefined -fno-sanitize-recover=undefined"
if [ ! -f "$out/build.ninja" ]; then
    CC=clang meson setup "$out" "$src" -Dbuildtype=debugoptimized \
        -Dc_args="-fsanitize=fuzzer-no-link $san" -Dc_link_args="$san" \
        -Db_lundef=false >/dev/null
fi
ninja -C "$out" libflexcms.a >/dev/null
rbio=""
grep -q FX_HAVE_RBIO "$out/build.ninja" && rbio="-lrbio"
grep -q FX_HAVE_MUMPS "$out/build.ninja" && rbio="$rbio -ldmumps_seq"
status=0
# The smoke run turns address randomization off too: libFuzzer's comparison
# tracing sees pointer values, which would otherwise steer the mutations.
norand=""
[ "$mode" = smoke ] && setarch "$(uname -m)" -R true 2>/dev/null && norand="setarch $(uname -m) -R"
# body is not in the default set: within seconds it finds faults inside
# Debian's libhdf5 1.10 itself on corrupt files, which flexcms cannot mend
# or step around: the smoke run's first finding (after 184 executions,
# 2026-12-20) is a leak in H5Fopen, the reader's first call after
# H5Fis_hdf5 (H5F_open -> H5G_mkroot -> H5O_msg_exists -> H5C_protect: the
# damaged root group's header block is never freed when the open fails);
# later ones a heap use-after-free in H5Aexists and terabyte allocations
# sized from damaged headers.  Reading attributes another way (H5Aiterate,
# H5Oget_info) walks the same object header code, and red_file.c already
# checks each dataset's shape and the file's size before it reads.  Run
# it with FUZZ_TARGETS=body to look for faults of ours in red_file.c.
for t in ${FUZZ_TARGETS:-inp msh unv mtx study pipeline}; do
    exe=$out/fuzz_$t
    extra=""
    [ "$t" = pipeline ] && extra="$src/tools/run_plan.c -I$src/tools"
    # shellcheck disable=SC2086
    clang -g -O1 -fsanitize=fuzzer $san -std=c17 -D_POSIX_C_SOURCE=200809L \
        -D_DEFAULT_SOURCE -I"$src/include" -isystem /usr/include/suitesparse \
        -I/usr/include/hdf5/serial -o "$exe" "$src/tests/fuzz/fuzz_$t.c" $extra \
        "$out/libflexcms.a" $rbio -lcholmod -lsuitesparseconfig -llapacke -llapack \
        -lopenblas -L/usr/lib/x86_64-linux-gnu/hdf5/serial -lhdf5 -lfyaml -lmatheval \
        -lxml2 -lm -lpthread
    # New inputs go to BUILD_DIR/corpus; the smoke run starts from the
    # checked-in corpus alone each time, so earlier runs do not change it.
    work=$out/corpus/$t
    [ "$mode" = smoke ] && { work=$out/smoke/$t; rm -rf "$work"; }
    mkdir -p "$work"
    log=$out/fuzz_$t.log
    # Smoke: about 10 s of executions per target on a quiet 2-core machine
    # (minutes under load; the matrix reader is the slowest per input).
    case $mode in
    smoke) runs=30000; [ "$t" = mtx ] && runs=8000
           limit="-seed=1 -runs=$runs" ;;
    *) limit="-max_total_time=$mode" ;;
    esac
    # FUZZ_RUNS=N: stop after N executions instead (the long campaign).
    [ -n "${FUZZ_RUNS:-}" ] && limit="-runs=$FUZZ_RUNS"
    t0=$(date +%s)
    # allocator_may_return_null: a corrupt HDF5 header makes the library ask
    # for terabytes, which glibc's malloc refuses with NULL (and HDF5 then
    # fails cleanly); ASan would abort instead.
    # tests/lsan.supp: libmatheval's leak on an expression that fails to
    # parse (the study and pipeline targets feed such expressions).
    if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 OPENBLAS_NUM_THREADS=1 \
        LSAN_OPTIONS=suppressions=$src/tests/lsan.supp \
        $norand "$exe" $limit -malloc_limit_mb=1024 -rss_limit_mb=2048 \
        -timeout=10 -max_len=65536 -artifact_prefix="$out/crash_${t}_" \
        "$work" "$src/tests/fuzz/corpus/$t" >"$log" 2>&1; then
        runs=$(grep -o 'Done [0-9]* runs' "$log" | tail -1)
        echo "fuzz_$t: ok ($runs in $(($(date +%s) - t0)) s)"
    else
        echo "fuzz_$t: FAILED, see $log"; tail -30 "$log"; status=1
    fi
done
exit $status
