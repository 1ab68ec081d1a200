# tests of dyn: executables registered with suite 'unit' (fast, also run under sanitizers) or 'dyn' (slower, end-to-end)
