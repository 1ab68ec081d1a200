# tests of formats: executables registered with suite 'unit' (fast, also run
# under sanitizers) or 'formats' (slower, end-to-end)
formats_inc = include_directories('../../src/fe', '..')
formats_data = meson.current_source_dir() / 'data'
formats_tests = {
  'formats_inp' : files('test_formats_inp.c'),
  'formats_mtx' : files('test_formats_mtx.c'),
  'formats_msh' : files('test_formats_msh.c'),
  'formats_unv' : files('test_formats_unv.c'),
  'formats_vtu' : files('test_formats_vtu.c'),
}
foreach name, src : formats_tests
  exe = executable('test_' + name, src, dependencies : flexcms_dep,
    include_directories : formats_inc,
    c_args : ['-DDATA_DIR="' + formats_data + '"'])
  test(name, exe, suite : 'unit', timeout : 60)
endforeach

vtu_field = executable('vtu_field', 'vtu_field.c', dependencies : flexcms_dep,
  include_directories : include_directories('..'))
if debian_python.found()
  test('assemble_scipy_meshio', debian_python,
    args : [files('py/assemble_check.py'), flexcms_exe, vtu_field, formats_data,
            meson.current_build_dir() / 'assemble_check'],
    suite : 'interop', timeout : 120)
endif
test('e2e_assemble', sh, args : [files('e2e_assemble.sh'), flexcms_exe, formats_data],
  suite : 'e2e')

model_compare = executable('model_compare', 'model_compare.c', dependencies : flexcms_dep)
gmsh = find_program('gmsh', required : false)
if gmsh.found()
  test('gmsh_inp_vs_msh', sh, args : [files('gmsh_check.sh'), gmsh.full_path(), model_compare,
                                      meson.current_build_dir() / 'gmsh_check'],
    suite : 'formats', timeout : 120)
endif

ccx_compare = executable('ccx_compare', 'ccx_compare.c', dependencies : flexcms_dep,
  include_directories : include_directories('..'))
ccx = find_program('ccx', required : false)
if debian_python.found()
  test('ccx_prestress', debian_python,
    args : [files('py/ccx_prestress.py'), flexcms_exe,
            meson.current_build_dir() / 'ccx_prestress'] +
           (ccx.found() ? [ccx.full_path()] : []),
    suite : 'interop', timeout : 120)
endif
if ccx.found() and gmsh.found() and debian_python.found()
  test('ccx_matrices_and_frequencies', debian_python,
    args : [files('py/ccx_check.py'), gmsh.full_path(), ccx.full_path(), ccx_compare,
            flexcms_exe, meson.current_build_dir() / 'ccx_check'],
    suite : 'formats', timeout : 300)
endif

# Single elements, materials and keywords: flexcms's K, M and frequencies
# against ccx's on the same deck (and *NODAL THICKNESS by mesh convergence).
if ccx.found() and debian_python.found()
  test('ccx_elements', debian_python,
    args : [files('py/ccx_elements.py'), ccx.full_path(), flexcms_exe,
            meson.current_build_dir() / 'ccx_elements'],
    suite : 'formats', timeout : 120)
endif

# Cyclic symmetry: a beam ring's 144 modes from one sector's solves for
# every nodal diameter (the whole ring is the reference).
if debian_python.found()
  test('cyclic_check', debian_python,
    args : [files('py/cyclic_check.py'), flexcms_exe, meson.current_build_dir() / 'cyclic_check'],
    suite : 'formats', timeout : 60)
endif

# CalculiX's own test decks (Debian calculix-ccx-test) whose first step is a
# *FREQUENCY: each matches ccx's frequencies or is refused, none differs;
# 38 of the 47 match today (the issue's goal: 30).
if debian_python.found()
  test('ccx_corpus', debian_python,
    args : [files('py/ccx_corpus.py'), flexcms_exe,
            '/usr/share/doc/calculix-ccx-test/examples/test',
            meson.current_build_dir() / 'ccx_corpus', '--min-match', '38'],
    suite : 'formats', timeout : 300)
endif

# The fuzz targets (tests/fuzz) replayed on the seed corpus and on the
# inputs of crashes found and fixed; tests/fuzz/run.sh does the fuzzing.
fuzz_dir = meson.current_source_dir() / '..' / 'fuzz'
foreach t : ['inp', 'msh', 'unv', 'mtx', 'study', 'pipeline', 'body']
  extra = t == 'pipeline' ? [meson.project_source_root() / 'tools' / 'run_plan.c'] : []
  exe = executable('fuzz_replay_' + t, ['../fuzz/fuzz_' + t + '.c', '../fuzz/replay.c'] + extra,
    dependencies : flexcms_dep,
    include_directories : include_directories('../../tools'))
  test('fuzz_replay_' + t, exe, args : [fuzz_dir / 'corpus' / t], suite : 'unit',
    timeout : 120)
endforeach
