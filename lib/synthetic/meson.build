hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/rng.cpp',
  'src/face_model.cpp',
  'src/face_renderer.cpp',
  'src/drive.cpp',
  'src/grid_speech.cpp',
  'src/speaker.cpp',
  'src/corpus.cpp',
)
