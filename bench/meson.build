# benchmarks: see bench/README.md (built, never run as tests)

# fe: assembly of the seed 002 box (bench/assembly.sh) and its frequencies
# with dense LAPACK (bench/irb6.sh).
fe_bench_inc = include_directories('../tests/fe', '../tests')
executable('bench_assembly', 'bench_assembly.c', dependencies : flexcms_dep,
  include_directories : fe_bench_inc)
executable('bench_irb6', 'bench_irb6.c', dependencies : flexcms_dep,
  include_directories : fe_bench_inc)

# eig: ARPACK-ng against the block Lanczos on the same factor (bench/modes.sh,
# docs/eigensolver.md).
arpack_lib = cc.find_library('arpack', required : false)
if arpack_lib.found()
  executable('modes_arpack', 'modes_arpack.c', dependencies : [flexcms_dep, arpack_lib])
endif
