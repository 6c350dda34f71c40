hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/block_pca.cpp',
  'src/kmeans.cpp',
  'src/nelder_mead.cpp',
  'src/pca.cpp',
  'src/pca_merge.cpp',
)
