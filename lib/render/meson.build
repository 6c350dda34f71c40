# Rendering: background addition (compositor*); reconstruction sources join
# the same list. Each file is compiled once it exists.
hf_lib_incdirs += include_directories('include')
foreach f : ['compositor.cpp', 'compositor_warp.cpp', 'compositor_paste.cpp', 'reconstructor.cpp',
          'temporal_filter.cpp']
  if fs.exists('src' / f)
    hf_lib_sources += files('src' / f)
  endif
endforeach
