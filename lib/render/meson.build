# Rendering: reconstruction (§11), background addition (§12, compositor*)
# and the inverse-s.d. temporal filter (of parameters; of colour choices:
# colour_filter).
hf_lib_incdirs += include_directories('include')
hf_lib_sources += files(
  'src/colour_filter.cpp',
  'src/colour_match.cpp',
  'src/compositor.cpp',
  'src/compositor_warp.cpp',
  'src/compositor_paste.cpp',
  'src/antialias.cpp',
  'src/footage_scale.cpp',
  'src/frame_analysis.cpp',
  'src/reconstructor.cpp',
  'src/temporal_filter.cpp',
)
