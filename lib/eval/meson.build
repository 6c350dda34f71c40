hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/judge.cpp',
  'src/judge_json.cpp',
  'src/loudness_baseline.cpp',
  'src/trajectory.cpp',
)
