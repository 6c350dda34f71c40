# PNG writing through libpng for the programs that write images (the
# command line's figures, the synthetic speaker's frames). A library of its
# own beside libhierface, so neither libhierface nor the GStreamer plugin
# links libpng, and nothing links OpenCV's imgcodecs (docs/architecture.md,
# "What each binary links").
png_dep = dependency('libpng', version: '>= 1.6')
hf_png_lib = static_library('hierface-png', files('src/png_writer.cpp'),
  include_directories: include_directories('include'),
  dependencies: [hierface_dep, png_dep],
  pic: true)
hierface_png_dep = declare_dependency(link_with: hf_png_lib,
  include_directories: include_directories('include'),
  dependencies: [hierface_dep])
