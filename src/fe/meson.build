# src/fe: sources are added to lib_sources here
