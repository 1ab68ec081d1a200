# src/dyn: mechanism model, floating-frame equations, generalized-alpha.
# Listed bottom-up (dyn_impl.h, docs/architecture.md): each file uses only
# the ones before it.
lib_sources += files('dyn_frame.c', 'dyn_floquet.c', 'dyn_body2.c', 'dyn_rigid3.c', 'dyn_flex3.c',
  'dyn_point.c', 'dyn_drive.c', 'dyn_joint2.c', 'dyn_joint3.c', 'dyn_eq.c', 'dyn_model.c',
  'dyn_integ.c', 'dyn_urdf.c', 'dyn_urdf_flex.c', 'dyn_urdf_make.c', 'dyn_stress.c', 'dyn_linear.c', 'dyn_ss.c', 'dyn_shoot.c', 'dyn_study.c',
  'dyn_frf.c', 'dyn_run.c', 'dyn_history.c')
