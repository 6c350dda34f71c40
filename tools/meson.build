# The `hierface` command line: main.cpp dispatches to one cmd_<name>.cpp
# per subcommand; every command is a thin layer over lib/ and plugins/common.
tool_sources = files('main.cpp', 'cli.cpp', 'audio_input.cpp', 'feature_output.cpp', 'landmark_cache.cpp', 'model_input.cpp', 'plot.cpp',
  'video_output.cpp')
tool_cpp_args = []
foreach c : ['features', 'speech', 'synthetic', 'track', 'build', 'inspect', 'modes', 'analyse',
          'judge', 'render', 'resynth']
  if fs.exists('cmd_' + c + '.cpp')
    tool_sources += files('cmd_' + c + '.cpp')
    tool_cpp_args += '-DHF_HAVE_CMD_' + c.to_upper()
  endif
endforeach
hierface_tool = executable('hierface', tool_sources,
  cpp_args: tool_cpp_args,
  dependencies: [hierface_gst_dep],
  install: true)
