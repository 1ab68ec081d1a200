# src/eig: sources are added to lib_sources here
