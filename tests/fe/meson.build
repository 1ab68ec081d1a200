# tests of fe: executables registered with suite 'unit' (fast, also run under
# sanitizers) or 'fe' (slower, end-to-end)
fe_unit_tests = {
  'fe_line' : files('test_fe_line.c'),
  'fe_input' : files('test_fe_input.c'),
  'fe_mpc' : files('test_fe_mpc.c'),
  'fe_continuum' : files('test_fe_continuum.c'),
  'fe_shell' : files('test_fe_shell.c'),
  'fe_field' : files('test_fe_field.c'),
  'fe_recover' : files('test_fe_recover.c'),
  'fe_geom' : files('test_fe_geom.c'),
  'fe_prestress' : files('test_fe_prestress.c'),
}
# fe_mpc also tests src/fe's internal T' A T (fe_elem_impl.h)
foreach name, src : fe_unit_tests
  exe = executable('test_' + name, src, dependencies : flexcms_dep,
    include_directories : include_directories('../../src/fe', '..'))
  test(name, exe, suite : ['unit', 'fe'], timeout : 120,
    env : ['OPENBLAS_NUM_THREADS=1'])
endforeach

# slower: the seed 002 box with the sparse eigensolver (about 5 s)
exe = executable('test_fe_irb6', files('test_fe_irb6.c'), dependencies : flexcms_dep,
  include_directories : include_directories('..'))
test('fe_irb6', exe, suite : 'fe-slow', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])

# STL surfaces: closed-surface check and enclosed mass properties; with gmsh
# and Debian's dart-doc also the KR5 bicep meshed into tet10 against them.
gmsh_stl = find_program('gmsh', required : false)
exe = executable('test_fe_stl', files('test_fe_stl.c'), dependencies : flexcms_dep,
  include_directories : include_directories('..'))
test('fe_stl', exe, args : gmsh_stl.found() ? [gmsh_stl.full_path()] : [],
  suite : ['unit', 'fe'], timeout : 120, env : ['OPENBLAS_NUM_THREADS=1'])
