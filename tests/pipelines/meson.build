# Launch-line tests: each pipelines/*.sh has a twin here run to EOS
# (render_lines makes its model with build/tools/hierface).
foreach p : ['launch_lines', 'render_lines', 'redub_lines']
  src = p + '.cpp'
  exe = executable('test_pipeline_' + p, src,
    dependencies: [test_common_dep, gst_dep, hierface_gst_dep, sndfile_dep])
  test('pipelines/' + p, exe, env: test_env, timeout: p == 'redub_lines' ? 1500 : 600, suite: 'pipelines', depends: [hierface_plugin, hierface_tool])
endforeach
