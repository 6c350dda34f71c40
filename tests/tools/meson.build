# Command-line tests: run build/tools/hierface as a user would.
foreach t : ['cli', 'track', 'build', 'judge', 'modes', 'render', 'linking', 'redub', 'select', 'eval', 'mcgurk']
  src = 'test_' + t + '.cpp'
  # modes, render and select check the tool's PNGs with cv::imread: an
  # independent decoder, so these test executables (only) link OpenCV's imgcodecs.
  extra = t in ['modes', 'render', 'select'] ? [opencv_imgcodecs_dep] : []
  # mcgurk reads the analysis JSON with nlohmann::json.
  extra += t == 'mcgurk' ? [json_dep] : []
  exe = executable('test_tools_' + t, src, dependencies: [test_common_dep, hierface_gst_dep, sndfile_dep] + extra)
  test('tools/' + t, exe, env: test_env, timeout: 900, suite: 'tools', depends: [hierface_tool, hierface_plugin])
endforeach
