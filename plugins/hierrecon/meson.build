# The hierrecon element over hf::render::Reconstructor (lib/render): GObject
# glue (gsthierrecon.cpp) and negotiation/rendering/pad functions
# (hierrecon_stream.cpp). The output timing and interpolation
# (ParamsTimeline) and the parameter cleaning, mapping and keyframe addition
# (ParamsCleaner) are lib/animation's.
plugin_sources += files('gsthierrecon.cpp', 'hierrecon_stream.cpp')
