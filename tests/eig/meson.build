# tests of eig: executables registered with suite 'unit' (fast, also run under sanitizers) or 'eig' (slower, end-to-end)
