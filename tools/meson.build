# The `hierface` command line: main.cpp dispatches to one cmd_<name>.cpp
# per subcommand; every command is a thin layer over lib/ and plugins/common.
tool_sources = files('main.cpp', 'cli.cpp', 'audio_input.cpp', 'feature_output.cpp', 'clip_tracking.cpp', 'model_input.cpp', 'plot.cpp',
  'synth_training.cpp', 'eval_report.cpp', 'video_output.cpp', 'detail_stage.cpp', 'footage_landmarks.cpp')
foreach c : ['features', 'speech', 'synthetic', 'track', 'build', 'inspect', 'modes', 'analyse',
          'judge', 'render', 'resynth', 'synth', 'select', 'eval', 'redub', 'detail', 'upgrade']
  tool_sources += files('cmd_' + c + '.cpp')
endforeach
# Figures go through lib/png (libpng); the tool links no OpenCV module
# beyond libhierface's core + imgproc (tests/tools/test_linking.cpp).
hierface_tool = executable('hierface', tool_sources,
  dependencies: [hierface_gst_dep, hierface_synthetic_dep, hierface_png_dep],
  install: true)
