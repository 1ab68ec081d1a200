# src/dyn: sources are added to lib_sources here
