# src/eig: sparse generalized eigensolver (block shift-invert Lanczos), Sturm
# count, dense LAPACK path.
lib_sources += files('eig_lanczos.c', 'eig_solve.c', 'eig_sturm.c')
