hf_lib_incdirs += include_directories('include')

# The builtin node layouts are the files in data/layouts, embedded verbatim at
# configure time so the library needs no data directory at run time. fs.read
# makes meson reconfigure when a layout file changes.
layout_conf = configuration_data()
layout_conf.set('MODEL1_LAYOUT', fs.read(meson.project_source_root() / 'data' / 'layouts' / 'model1.layout'))
layout_conf.set('MODEL2_LAYOUT', fs.read(meson.project_source_root() / 'data' / 'layouts' / 'model2.layout'))
builtin_layouts_cpp = configure_file(
  input: 'src/builtin_layouts.cpp.in',
  output: 'builtin_layouts.cpp',
  configuration: layout_conf,
  format: 'meson')

hf_lib_sources += files(
  'src/forehead.cpp',
  'src/layout.cpp',
  'src/photometric.cpp',
  'src/yiq.cpp',
)
hf_lib_sources += builtin_layouts_cpp

install_data(meson.project_source_root() / 'data' / 'layouts' / 'model1.layout',
  meson.project_source_root() / 'data' / 'layouts' / 'model2.layout',
  install_dir: hierface_data_dir / 'layouts')
