# tests of reduce: executables registered with suite 'unit' (fast, also run under sanitizers) or 'reduce' (slower, end-to-end)
red_unit_tests = {
  'red_guyan' : files('test_red_guyan.c'),
}
foreach name, src : red_unit_tests
  exe = executable('test_' + name, src, dependencies : flexcms_dep,
    include_directories : include_directories('..'))
  test(name, exe, suite : 'unit', timeout : 120)
endforeach
