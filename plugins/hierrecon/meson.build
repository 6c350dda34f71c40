# The hierrecon element over hf::render::Reconstructor (lib/render): GObject
# glue (gsthierrecon.cpp), negotiation/rendering/pad functions
# (hierrecon_stream.cpp), and in plain C++ the output timing and
# interpolation (recon_timeline.cpp) and the parameter cleaning, mapping and
# keyframe addition (recon_params.cpp).
plugin_sources += files('gsthierrecon.cpp', 'hierrecon_stream.cpp', 'recon_timeline.cpp', 'recon_params.cpp')
