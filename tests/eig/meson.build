# tests of eig: executables registered with suite 'unit' (fast, also run under sanitizers) or 'eig' (slower, end-to-end)
eig_test = executable('test_eig_solve', 'test_eig_solve.c', dependencies : flexcms_dep,
  include_directories : include_directories('..'),
  c_args : ['-DDATA_DIR="' + meson.project_source_root() / 'data' + '"'])
test('eig_solve', eig_test, suite : 'unit', timeout : 300,
  env : ['OPENBLAS_NUM_THREADS=1'])
test('modes_cli', sh, args : [files('modes_cli.sh'), flexcms_exe, data_dir],
  suite : 'e2e', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 120)
