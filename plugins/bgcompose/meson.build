# The bgcompose element: GstVideoAggregator glue (gstbgcompose.cpp) over
# hf::render::Compositor (lib/render).
plugin_sources += files('gstbgcompose.cpp')
