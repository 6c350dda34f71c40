# The keyframesrc element: GObject glue (GstBaseSrc) over
# hf::animation::KeyframePlayer; the model supplies node s.d. and meanings.
plugin_sources += files('gstkeyframesrc.cpp')
