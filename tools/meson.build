cli_sources = files('cli_main.c', 'cli_engine.c', 'cli.c', 'cmd_inspect.c', 'cmd_info.c', 'cmd_export.c',
  'cmd_assemble.c', 'cmd_simulate.c', 'cmd_reduce.c', 'cmd_compare.c', 'red_cli.c', 'cli_model.c',
  'cmd_run.c', 'cmd_run_stress.c', 'run_case.c', 'run_plan.c', 'run_report.c', 'run_draw.c', 'run_stage.c', 'run_ninja.c', 'run_snake.c', 'run_exec.c', 'cmd_modes.c',
  'cmd_linearize.c', 'cmd_frf.c', 'frf_print.c', 'cmd_stability.c', 'cmd_link.c')
# report.html: the report's Markdown through cmark-gfm and its table extension
cmark_dep = [dependency('libcmark-gfm'),
  meson.get_compiler('c').find_library('cmark-gfm-extensions')]
flexcms_exe = executable('flexcms', ['flexcms.c', cli_sources],
  dependencies : [flexcms_dep, cmark_dep],
  install : true)

# The PETSc/SLEPc engine (--engine slepc): the same command objects with
# the core minus its sequential-MUMPS Sturm count (src/par/meson.build).
if have_slepc
  flexcms_slepc_exe = executable('flexcms-slepc', 'flexcms_slepc.c',
    objects : [libflexcms.extract_objects(lib_sources),
               flexcms_exe.extract_objects(cli_sources)],
    link_with : par_lib,
    include_directories : [inc, par_inc],
    dependencies : [core_deps, cmark_dep, petsc_dep, slepc_dep, mpi_dep],
    install : true)
endif
