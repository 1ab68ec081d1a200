# Model storage, the assembled system, elements and assembly.
lib_sources += files(
  'fe_model.c',
  'fe_system.c',
  'fe_assemble.c',
  'fe_elem.c',
  'fe_elem_truss.c',
  'fe_elem_beam.c',
  'fe_elem_beam3.c',
  'fe_mpc.c',
  'fe_elem_iso.c',
  'fe_elem_shell.c',
  'fe_field.c',
  'fe_geom.c',
  'fe_prestress.c',
  'fe_recover.c',
  'fe_cyclic.c',
)



# File formats: mesh and matrix import, export.
lib_sources += files(
  'fe_read.c',
  'fe_read_inp.c',
  'fe_read_msh.c',
  'fe_read_unv.c',
  'fe_read_rb.c',
  'fe_read_mtx.c',
  'fe_load.c',
  'fe_write_mtx.c',
  'fe_write_vtu.c',
  'fe_stl.c',
)

# SuiteSparse's RBio reads Rutherford-Boeing files where it is installed.
rbio_dep = cc.find_library('rbio', required : false)
if rbio_dep.found() and cc.has_header('RBio.h', args : '-I/usr/include/suitesparse')
  deps += rbio_dep
  add_project_arguments('-DFX_HAVE_RBIO=1', language : 'c')
endif
