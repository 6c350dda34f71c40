# docs/element-reference.md is generated from gst-inspect-1.0: this test
# regenerates it (into a temporary file) and fails with a diff when the
# committed file is stale. It skips (exit 77) in a build that disables an
# element the reference documents.
docs_python = find_program('/usr/bin/python3', 'python3', required: false)
docs_inspect = find_program('gst-inspect-1.0', required: false)
if docs_python.found() and docs_inspect.found()
  test('docs/element-reference', docs_python,
    args: [meson.project_source_root() / 'scripts' / 'gen-element-docs.py',
           '--build-root', meson.project_build_root(), '--check'],
    env: test_env, suite: 'docs', timeout: 120, depends: [hierface_plugin])
endif
