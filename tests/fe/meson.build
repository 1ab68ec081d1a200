# tests of fe: executables registered with suite 'unit' (fast, also run under sanitizers) or 'fe' (slower, end-to-end)
