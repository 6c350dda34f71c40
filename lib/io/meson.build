hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/hdf5_handle.cpp',
  'src/model_writer.cpp',
  'src/model_reader.cpp',
  'src/pca_io.cpp',
)
