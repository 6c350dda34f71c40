# Launch-line tests: each pipelines/*.sh has a twin here run to EOS
# (render_lines makes its model with build/tools/hierface).
foreach p : ['launch_lines', 'render_lines']
  src = p + '.cpp'
  exe = executable('test_pipeline_' + p, src,
    dependencies: [test_common_dep, gst_dep, hierface_gst_dep])
  test('pipelines/' + p, exe, env: test_env, timeout: 600, suite: 'pipelines', depends: [hierface_plugin, hierface_tool])
endforeach
