# Unit tests (suite 'unit', also run under the sanitizers), end-to-end tests
# of the command line ('e2e'), and checks with real clients ('interop').
unit_tests = {
  'base_sparse' : files('test_base_sparse.c'),
  'base_dense' : files('test_base_dense.c'),
  'base_io' : files('test_base_io.c'),
  'base_yaml' : files('test_base_yaml.c'),
  'base_plot' : files('test_base_plot.c'),
  'base_expr' : files('test_base_expr.c'),
}
unit_exe = {}
foreach name, src : unit_tests
  exe = executable('test_' + name, src, dependencies : flexcms_dep)
  test(name, exe, suite : 'unit', timeout : 300)
  unit_exe += {name : exe}
endforeach
# fx_test_done fails a program that ran no check
test('fx_test_empty', executable('test_fx_test_empty', files('test_fx_test_empty.c'),
  dependencies : flexcms_dep), suite : 'unit', should_fail : true)

data_dir = meson.project_source_root() / 'data'
sh = find_program('sh')
test('cli_basics', sh, args : [files('e2e/cli_basics.sh'), flexcms_exe, data_dir],
  suite : 'e2e')
test('compare_pairing', sh, args : [files('e2e/compare_pairing.sh'), flexcms_exe],
  suite : 'e2e')
test('model_sources', sh, args : [files('e2e/model_sources.sh'), flexcms_exe,
  meson.current_source_dir() / 'reduce' / 'data' / 'beam_free.inp'], suite : 'e2e')
gmsh_prog = find_program('gmsh', required : false)
if gmsh_prog.found()
  test('gmsh_inp_faces', sh, args : [files('e2e/gmsh_inp_faces.sh'), flexcms_exe,
    gmsh_prog.full_path(), data_dir / 'studies' / 'tet10-link' / 'link.geo'],
    suite : 'e2e', timeout : 120)
  test('certify_rule', sh, args : [files('e2e/certify_rule.sh'), flexcms_exe,
    gmsh_prog.full_path(), meson.current_source_dir() / 'reduce' / 'data' / 'beam_free.inp'],
    suite : 'e2e', timeout : 180)
  test('set_names', sh, args : [files('e2e/set_names.sh'), flexcms_exe,
    meson.current_source_dir() / 'reduce' / 'data' / 'beam_free.inp',
    gmsh_prog.full_path(), data_dir / 'studies' / 'tet10-link' / 'link.geo'],
    suite : 'e2e', timeout : 120)
endif
test('output_sets', sh, args : [files('e2e/output_sets.sh'), flexcms_exe, data_dir],
  suite : 'e2e')
test('progress_lines', sh, args : [files('e2e/progress_lines.sh'), flexcms_exe,
  meson.current_source_dir() / 'reduce' / 'data' / 'beam_free.inp'], suite : 'e2e')
test('long_names', sh, args : [files('e2e/long_names.sh'), flexcms_exe], suite : 'e2e')
test('run_quiet', sh, args : [files('e2e/run_quiet.sh'), flexcms_exe], suite : 'e2e')
test('run_frf', sh, args : [files('e2e/run_frf.sh'), flexcms_exe, data_dir],
  suite : 'e2e')
test('run_stability', sh, args : [files('e2e/run_stability.sh'), flexcms_exe, data_dir],
  suite : 'e2e', timeout : 120)
test('type_names', sh, args : [files('e2e/type_names.sh'), flexcms_exe, data_dir],
  suite : 'e2e')
test('reduce_ring', sh, args : [files('e2e/reduce_ring.sh'), flexcms_exe,
  meson.current_source_dir() / 'reduce' / 'data' / 'bar_rbe3.inp'], suite : 'e2e')

# Debian's python3 (not a pyenv one) has python3-scipy.
debian_python = find_program('/usr/bin/python3', required : false)
mm_copy = executable('mm_copy', 'mm_copy.c', dependencies : flexcms_dep)
if debian_python.found()
  test('report_escape', sh, args : [files('e2e/report_escape.sh'), flexcms_exe,
    debian_python.full_path(), data_dir], suite : 'e2e')
  test('report_names', sh, args : [files('e2e/report_names.sh'), flexcms_exe,
    debian_python.full_path(), data_dir], suite : 'e2e')
  test('progress_tty', debian_python, args : [files('e2e/progress_tty.py'), flexcms_exe,
    meson.current_source_dir() / 'reduce' / 'data' / 'beam_free.inp'], suite : 'e2e')
  test('cli_output', debian_python, args : [files('e2e/cli_output.py'), flexcms_exe,
    data_dir, meson.current_build_dir() / 'cli_output'], suite : 'e2e', timeout : 120)
  test('report_mechanism', debian_python, args : [files('e2e/report_mechanism.py'),
    flexcms_exe, meson.current_build_dir() / 'report_mechanism'], suite : 'e2e')
  test('docs_truth', debian_python, args : [files('e2e/docs_truth.py'), flexcms_exe,
    meson.project_source_root()], suite : 'e2e', timeout : 120)
  test('docs_refs', debian_python, args : [files('e2e/docs_refs.py'), flexcms_exe,
    meson.project_source_root()], suite : 'e2e', timeout : 120)
  test('gauge_at', sh, args : [files('e2e/gauge_at.sh'), flexcms_exe, debian_python.full_path(),
    meson.current_source_dir() / 'reduce' / 'data' / 'beam_free.inp'], suite : 'e2e')
  test('run_program', sh, args : [files('e2e/run_program.sh'), flexcms_exe,
    debian_python.full_path(), data_dir], suite : 'e2e', timeout : 120)
  test('scipy_matrix_market', debian_python,
    args : [files('py/scipy_mm.py'), mm_copy, meson.current_build_dir() / 'scipy_mm'],
    suite : 'interop', timeout : 120)
endif

rsvg_convert = find_program('rsvg-convert', required : false)
if debian_python.found() and rsvg_convert.found()
  test('compare_plot', sh, args : [files('e2e/compare_plot.sh'), flexcms_exe,
    debian_python.full_path(), rsvg_convert.full_path(),
    meson.current_source_dir() / 'reduce' / 'data' / 'beam_free.inp'], suite : 'interop')
  test('plot_inside', sh, args : [files('e2e/plot_inside.sh'), flexcms_exe,
    unit_exe['base_plot'], debian_python.full_path(), rsvg_convert.full_path()],
    suite : 'interop')
endif

valgrind = find_program('valgrind', required : false)
if valgrind.found()
  test('valgrind_cli_inspect', valgrind,
    args : ['--leak-check=full', '--errors-for-leak-kinds=definite,indirect',
            '--error-exitcode=99', '--quiet',
            flexcms_exe, 'inspect', data_dir / 'examples' / 'bar10_K.mtx'],
    env : ['OPENBLAS_NUM_THREADS=1'],
    suite : 'valgrind', timeout : 300)
endif

subdir('fe')
subdir('formats')
subdir('eig')
subdir('reduce')
subdir('dyn')
subdir('studies')

# The PETSc/SLEPc engine on 2 MPI ranks against the serial path (suite
# 'par'); without the backend, a visible skip that checks its message.
if have_slepc
  mpirun_prog = find_program('mpirun', required : false)
  if debian_python.found() and mpirun_prog.found()
    test('par_agree', debian_python,
      args : [files('par/par_agree.py'), flexcms_exe, mpirun_prog.full_path(), data_dir,
              meson.current_source_dir() / 'reduce' / 'data',
              files('../bench/box_deck.py'), meson.current_build_dir() / 'par_agree'],
      depends : flexcms_slepc_exe, suite : 'par', timeout : 600)
  endif
else
  test('par_not_built', sh, args : [files('par/not_built.sh'), flexcms_exe, data_dir],
    suite : 'par')
endif
