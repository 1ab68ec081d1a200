# Craig-Bampton reduction and the reduced body.  red_modes.c (fixed-interface
# modes through src/eig) replaces red_modes_none.c once eig_solve_factored
# is on main.
lib_sources += files('red_body.c', 'red_cb.c', 'red_file.c', 'red_select.c', 'red_modes.c')
