# The hierrecon element: GObject glue (gsthierrecon.cpp) over
# hf::render::Reconstructor (lib/render), with the output timing and
# interpolation (recon_timeline.cpp) and the parameter cleaning, mapping and
# keyframe addition (recon_params.cpp) in plain C++.
plugin_sources += files('gsthierrecon.cpp', 'recon_timeline.cpp', 'recon_params.cpp')
