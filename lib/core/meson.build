hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/corpus.cpp',
  'src/error.cpp',
  'src/json_lines.cpp',
  'src/landmark_cache.cpp',
  'src/landmark_file.cpp',
  'src/landmark_playback.cpp',
  'src/landmark_scheme.cpp',
  'src/model_cache.cpp',
  'src/progress.cpp',
  'src/paths.cpp',
  'src/text.cpp',
  'src/word_alignment.cpp',
)
