# Model storage, the assembled system, elements and assembly.
lib_sources += files(
  'fe_model.c',
  'fe_system.c',
)



# File formats: mesh and matrix import, export.
lib_sources += files(
)
