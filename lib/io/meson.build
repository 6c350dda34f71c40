hf_lib_incdirs += include_directories('include')
# In libhierface: ModelReader / ModelWriter, the loader of their back-end,
# and what is built on them without touching HDF5 (PCA groups).
hf_lib_sources += files(
  'src/model_file.cpp',
  'src/backend_loader.cpp',
  'src/pca_io.cpp',
)
# The HDF5 back-end, a module of its own (libhierface-hdf5.so, built by the
# top-level meson.build beside libhierface.so) loaded the first time a model
# is opened, so processes that never open one do not load libhdf5's ~35
# libraries (src/model_backend.hpp).
hf_hdf5_backend_sources = files(
  'src/hdf5_backend.cpp',
  'src/file_mapping.cpp',
  'src/hdf5_handle.cpp',
  'src/model_reader.cpp',
  'src/model_writer.cpp',
)
