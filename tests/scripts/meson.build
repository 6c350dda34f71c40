# scripts/redub-page.py (the demo page of scripts/run-demo.sh), run with the
# system Python as the demo runs it.
scripts_python = find_program('/usr/bin/python3', 'python3', required: false)
if scripts_python.found()
  test('scripts/redub-page', scripts_python,
    args: [meson.current_source_dir() / 'test_redub_page.py'],
    env: test_env, suite: 'scripts', timeout: 120)
endif
