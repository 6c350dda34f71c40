# Command-line tests: run build/tools/hierface as a user would.
foreach t : ['cli', 'track', 'build', 'judge', 'modes', 'render', 'redub']
  src = 'test_' + t + '.cpp'
  exe = executable('test_tools_' + t, src, dependencies: [test_common_dep, hierface_gst_dep, sndfile_dep])
  test('tools/' + t, exe, env: test_env, timeout: 900, suite: 'tools', depends: [hierface_tool, hierface_plugin])
endforeach
