# benchmarks: see bench/README.md

# fe: assembly of the seed 002 box (bench/assembly.sh) and its frequencies
# with dense LAPACK (bench/irb6.sh).
fe_bench_inc = include_directories('../tests/fe', '../tests')
executable('bench_assembly', 'bench_assembly.c', dependencies : flexcms_dep,
  include_directories : fe_bench_inc)
executable('bench_irb6', 'bench_irb6.c', dependencies : flexcms_dep,
  include_directories : fe_bench_inc)
