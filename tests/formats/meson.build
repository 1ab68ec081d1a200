# tests of formats: executables registered with suite 'unit' (fast, also run under sanitizers) or 'formats' (slower, end-to-end)
