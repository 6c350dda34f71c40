hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/generalised_procrustes.cpp',
  'src/pdm.cpp',
  'src/procrustes.cpp',
  'src/shape2d.cpp',
)
hf_lib_sources += files('src/triangulation.cpp')
hf_lib_sources += files('src/piecewise_affine.cpp')
