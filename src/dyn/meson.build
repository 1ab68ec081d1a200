# src/dyn: mechanism model, floating-frame equations, generalized-alpha.
lib_sources += files('dyn_model.c', 'dyn_eq.c', 'dyn_joint3.c', 'dyn_flex3.c', 'dyn_integ.c',
  'dyn_study.c',
  'dyn_run.c', 'dyn_linear.c', 'dyn_urdf.c')
