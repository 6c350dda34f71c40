# GStreamer glue shared by the plugin and the command line: the media reader
# (clipsrc), stream caps, frame wrapping. plugins/common/meson.build sets
# hierface_gst_sources.
hierface_gst_sources = []
subdir('common')
hierface_gst = static_library('hierface-gst', hierface_gst_sources,
  include_directories: include_directories('common/include'),
  dependencies: [hierface_dep, gst_dep, gstbase_dep, gstvideo_dep, gstaudio_dep, gstapp_dep],
  # where an installed command line finds the plugin (hierface_elements.cpp)
  cpp_args: ['-DHF_PLUGIN_INSTALL_DIR="' + (get_option('prefix') / get_option('libdir') / 'gstreamer-1.0') + '"'],
  pic: true)
hierface_gst_dep = declare_dependency(link_with: hierface_gst,
  include_directories: include_directories('common/include'),
  dependencies: [hierface_dep, gst_dep, gstbase_dep, gstvideo_dep, gstaudio_dep, gstapp_dep])

# The plugin: one plugin.cpp with only GST_ELEMENT_REGISTER lines plus one
# folder per element, each appending to plugin_sources when its feature
# option is enabled.
plugin_sources = files('plugin.cpp')
plugin_cpp_args = ['-DPACKAGE="hierface"', '-DVERSION="' + meson.project_version() + '"']
foreach e : ['clipsrc', 'mfcc', 'landmarktrack', 'keyframesrc', 'hierrecon', 'bgcompose', 'hmcmsynth']
  if not get_option(e).disabled()
    subdir(e)
    plugin_cpp_args += '-DHF_HAVE_' + e.to_upper()
  endif
endforeach

hierface_plugin = shared_module('gsthierface', plugin_sources,
  cpp_args: plugin_cpp_args,
  dependencies: [hierface_gst_dep],
  gnu_symbol_visibility: 'hidden',
  install: true,
  install_dir: get_option('libdir') / 'gstreamer-1.0')
