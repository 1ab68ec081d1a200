lib_sources += files('red_body.c')
