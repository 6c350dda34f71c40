# The `hierface` command line: main.cpp dispatches to one cmd_<name>.cpp
# per subcommand; every command is a thin layer over lib/ and plugins/common.
tool_sources = files('main.cpp', 'cli.cpp', 'audio_input.cpp', 'feature_output.cpp', 'clip_tracking.cpp', 'model_input.cpp',
  'synth_training.cpp', 'eval_report.cpp', 'video_output.cpp', 'detail_stage.cpp', 'footage_landmarks.cpp',
  'mcgurk_clips.cpp', 'report_runner.cpp', 'resources.cpp', 'subprocess.cpp')
# The options of the commands (one struct each, on CLI11) and the groups they share.
tool_sources += files('common_options.cpp', 'report_options.cpp')
# CLI11 (Debian libcli11-dev, header-only): the subcommands' argument parser.
cli11_dep = dependency('CLI11')
# hierface resynth's before/after strip.
tool_sources += files('before_after_strip.cpp')
foreach c : ['features', 'speech', 'synthetic', 'track', 'build', 'inspect', 'modes', 'analyse',
          'judge', 'render', 'resynth', 'synth', 'select', 'eval', 'redub', 'detail', 'upgrade',
          'mcgurk', 'mcgurk_stimuli', 'mcgurk_analyse']
  tool_sources += files('cmd_' + c + '.cpp')
endforeach
# Pictures (mode grids, resynth's strip) go through lib/png (libpng), plots
# through matplotlib (reports/*.py); the tool links no OpenCV module beyond
# libhierface's core + imgproc (tests/tools/test_linking.cpp).
hierface_tool = executable('hierface', tool_sources,
  dependencies: [hierface_gst_dep, hierface_synthetic_dep, hierface_png_dep, cli11_dep],
  # Where resources.cpp finds reports/, web/ and data/: the source tree (a
  # build tree runs uninstalled), else the installed share/hierface.
  cpp_args: ['-DHIERFACE_SOURCE_DIR="' + meson.project_source_root() + '"',
             '-DHIERFACE_SHARE_DIR="' + hierface_data_dir + '"'],
  install: true)

# The files the command line finds through resources.cpp once installed.
install_data(files('../reports/hfreport.py', '../reports/mcgurk.py', '../reports/eval.py', '../reports/analyse.py',
    '../reports/modes.py', '../reports/select.py'), install_dir: hierface_data_dir / 'reports')
install_data(files('../web/mcgurk/index.html', '../web/mcgurk/mcgurk.js', '../web/mcgurk/mcgurk.css'),
  install_dir: hierface_data_dir / 'web' / 'mcgurk')
install_data(files('../data/mcgurk/grid-letters.tsv', '../data/mcgurk/thesis-table-12-1.tsv'),
  install_dir: hierface_data_dir / 'mcgurk')
