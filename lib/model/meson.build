hf_lib_incdirs += include_directories('include')

hf_lib_sources += files(
  'src/appearance_model.cpp',
  'src/colour_lut.cpp',
  'src/mode_meaning.cpp',
  'src/model_builder.cpp',
  'src/node_model.cpp',
  'src/node_model_io.cpp',
  'src/patch_spill.cpp',
  'src/speaker_model.cpp',
)
