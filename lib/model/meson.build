hf_lib_incdirs += include_directories('include')

# model_builder.cpp runs the build stages of build_stages.hpp (build_*.cpp).
hf_lib_sources += files(
  'src/appearance_model.cpp',
  'src/build_appearance.cpp',
  'src/build_detail.cpp',
  'src/build_parallel.cpp',
  'src/build_photometric.cpp',
  'src/build_shapes.cpp',
  'src/build_texture_pca.cpp',
  'src/build_textures.cpp',
  'src/colour_lut.cpp',
  'src/detail_builder.cpp',
  'src/detail_layer.cpp',
  'src/mode_meaning.cpp',
  'src/model_builder.cpp',
  'src/node_model.cpp',
  'src/node_model_io.cpp',
  'src/patch_spill.cpp',
  'src/speaker_model.cpp',
  'src/texture_model.cpp',
)
