# scripts/redub-page.py (the demo page of scripts/run-demo.sh), run with the
# system Python as the demo runs it.
scripts_python = find_program('/usr/bin/python3', 'python3', required: false)
if scripts_python.found()
  test('scripts/redub-page', scripts_python,
    args: [meson.current_source_dir() / 'test_redub_page.py'],
    env: test_env, suite: 'scripts', timeout: 120)
endif
# lib/ stays free of GStreamer and GLib: checked on the real build (compile
# commands, every public header, libhierface's linked libraries).
if scripts_python.found()
  test('scripts/lib-independent', scripts_python,
    args: [meson.current_source_dir() / 'test_lib_independent.py'],
    env: test_env, suite: 'scripts', timeout: 300, depends: [libhierface, hf_synthetic_lib])
endif
