# tests of dyn: executables registered with suite 'unit' (fast, also run under sanitizers) or 'dyn' (slower, end-to-end)
dyn_tests = {
  'dyn_rigid' : files('test_dyn_rigid.c'),
  'dyn_spatial' : files('test_dyn_spatial.c'),
  'dyn_linear' : files('test_dyn_linear.c'),
  'dyn_joints3' : files('test_dyn_joints3.c'),
  'dyn_spatial_flex' : files('test_dyn_spatial_flex.c'),
  'dyn_arm' : files('test_dyn_arm.c'),
  'dyn_urdf' : files('test_dyn_urdf.c'),
  'dyn_stress' : files('test_dyn_stress.c'),
  'dyn_floquet' : files('test_dyn_floquet.c'),
  'dyn_history' : files('test_dyn_history.c'),
  'dyn_spinup' : files('test_dyn_spinup.c'),
  'dyn_shoot' : files('test_dyn_shoot.c'),
  'dyn_buckling' : files('test_dyn_buckling.c'),
}
foreach name, src : dyn_tests
  exe = executable('test_' + name, src, dependencies : flexcms_dep,
    include_directories : include_directories('..'))
  test(name, exe, suite : 'unit', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
endforeach
exe = executable('test_dyn_flex', files('test_dyn_flex.c'), dependencies : flexcms_dep,
  include_directories : include_directories('..'))
test('dyn_flex', exe, suite : 'unit', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
test('simulate_e2e', sh, args : [files('simulate_e2e.sh'), flexcms_exe, data_dir],
  suite : 'e2e', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 120)
test('spatial_view_e2e', sh, args : [files('spatial_view_e2e.sh'), flexcms_exe],
  suite : 'e2e', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 60)
test('recovery_point_e2e', sh, args : [files('recovery_point_e2e.sh'), flexcms_exe],
  suite : 'e2e', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 60)
test('momentum_e2e', sh, args : [files('momentum_e2e.sh'), flexcms_exe],
  suite : 'e2e', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 60)
test('stability_e2e', sh, args : [files('stability_e2e.sh'), flexcms_exe, data_dir],
  suite : 'e2e', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 120)
test('linearize_e2e', sh, args : [files('linearize_e2e.sh'), flexcms_exe, data_dir],
  suite : 'e2e', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 120)
gmsh_dyn = find_program('gmsh', required : false)
if gmsh_dyn.found() and debian_python.found()
  test('irb6_linear', debian_python,
    args : [files('irb6_linear.py'), flexcms_exe, gmsh_dyn.full_path(), files('arm_box.geo'),
            meson.current_build_dir() / 'irb6_linear'],
    suite : 'dyn', timeout : 300)
endif
if gmsh_dyn.found()
  exe = executable('test_dyn_box_sag', files('test_dyn_box_sag.c'), dependencies : flexcms_dep,
    include_directories : include_directories('..'))
  test('dyn_box_sag', exe,
    args : [gmsh_dyn.full_path(),
            meson.project_source_root() / 'data' / 'studies' / 'irb6-upper-arm' / 'arm.geo',
            meson.current_build_dir() / 'dyn_box_sag'],
    suite : 'dyn', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
endif
exe = executable('test_dyn_stability', files('test_dyn_stability.c'), dependencies : flexcms_dep,
  include_directories : include_directories('..'))
test('dyn_stability', exe, args : [data_dir], suite : 'dyn', timeout : 300,
  env : ['OPENBLAS_NUM_THREADS=1'])
exe = executable('test_dyn_seeds', files('test_dyn_seeds.c'), dependencies : flexcms_dep,
  include_directories : include_directories('..'))
test('dyn_seeds', exe, suite : 'dyn', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
if valgrind.found()
  test('valgrind_simulate', valgrind,
    args : ['--leak-check=full', '--errors-for-leak-kinds=definite,indirect',
            '--error-exitcode=99', '--quiet', flexcms_exe, 'simulate', '-q', '--t-end', '0.005',
            data_dir / 'studies' / 'seed001' / 'fourbar.yaml',
            '-o', meson.current_build_dir() / 'valgrind_simulate.out'],
    env : ['OPENBLAS_NUM_THREADS=1'], suite : 'valgrind', timeout : 300)
endif
# The KUKA KR5 of Debian's dart-doc against MuJoCo (libmujoco-dev): both
# installed by tools/quickstart.sh; skipped when either is missing.
fs = import('fs')
mujoco_dep = cc.find_library('mujoco', required : false,
  has_headers : ['mujoco/mujoco.h'])
kr5_urdf = '/usr/share/doc/dart/data/urdf/KR5/KR5 sixx R650.urdf'
if mujoco_dep.found() and fs.exists(kr5_urdf)
  exe = executable('test_dyn_urdf_mujoco', files('test_dyn_urdf_mujoco.c'),
    dependencies : [flexcms_dep, mujoco_dep], include_directories : include_directories('..'))
  test('dyn_urdf_mujoco', exe, args : [kr5_urdf, meson.current_build_dir() / 'urdf_mujoco'],
    suite : 'unit', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
endif
# flexcms link on the KR5's bicep: gmsh's tet10 of its STL, the mass
# properties against the STL's divergence theorem, free-free frequencies
# against flexcms modes of the same deck, bad inputs.
if fs.exists(kr5_urdf) and gmsh_dyn.found() and debian_python.found()
  test('urdf_link', debian_python,
    args : [files('urdf_link.py'), flexcms_exe, gmsh_dyn.full_path(), kr5_urdf,
            meson.current_build_dir() / 'urdf_link'],
    suite : 'dyn', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
  test('urdf_flex_robot', debian_python,
    args : [files('urdf_flex_robot.py'), flexcms_exe, gmsh_dyn.full_path(), kr5_urdf,
            meson.current_build_dir() / 'urdf_flex_robot'],
    suite : 'dyn', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
  test('urdf_fixed_child', debian_python,
    args : [files('urdf_fixed_child.py'), flexcms_exe, gmsh_dyn.full_path(), kr5_urdf,
            meson.current_build_dir() / 'urdf_fixed_child'],
    suite : 'dyn', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
  test('kr5_flexible', debian_python,
    args : [files('kr5_flexible.py'), meson.project_build_root() / 'tools',
            meson.project_source_root(), meson.current_build_dir() / 'kr5_flexible'],
    depends : flexcms_exe, suite : 'dyn', timeout : 300, env : ['OPENBLAS_NUM_THREADS=1'])
endif
# The files of src/dyn call each other one way (nm of the library's objects),
# and the check finds a planted cycle.
nm_prog = find_program('nm', required : false)
if nm_prog.found() and debian_python.found()
  test('dyn_layers', debian_python, args : [files('dyn_layers.py'), nm_prog.full_path(), libflexcms,
                                           meson.project_source_root() / 'docs' / 'architecture.md'],
    suite : 'unit')
  test('dyn_layers_planted', debian_python,
    args : [files('dyn_layers.py'), '--planted', files('data/planted_cycle.nm')], suite : 'unit')
endif
if debian_python.found()
  test('ss_scipy', debian_python,
    args : [files('ss_scipy.py'), flexcms_exe, data_dir, meson.current_build_dir() / 'ss_scipy'],
    suite : 'interop', env : ['OPENBLAS_NUM_THREADS=1'], timeout : 120)
endif
