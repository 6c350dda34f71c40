# Browser tests of the web runners (web/): headless Chromium driven by
# playwright-core (package.json here; run_browser_test.sh installs it with
# npm ci when missing). Skipped without node or chromium unless CI=true.
mcgurk_check_results = executable('mcgurk_check_results', 'mcgurk_check_results.cpp',
  dependencies: [hierface_dep, json_dep])
test('web/mcgurk', find_program('run_browser_test.sh'),
  args: [files('mcgurk_runner.mjs'), meson.project_source_root() / 'web' / 'mcgurk',
         meson.current_build_dir() / 'mcgurk', mcgurk_check_results.full_path(),
         meson.project_source_root() / 'data' / 'mcgurk' / 'grid-letters.tsv'],
  depends: mcgurk_check_results, env: test_env, timeout: 300, suite: 'web')
