# tests of reduce: executables registered with suite 'unit' (fast, also run under sanitizers) or 'reduce' (slower, end-to-end)
