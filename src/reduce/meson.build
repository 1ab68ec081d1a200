# src/reduce: sources are added to lib_sources here
