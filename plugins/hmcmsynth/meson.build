# The hmcmsynth element over hf::speech2face (lib/speech2face): GObject glue
# (gsthmcmsynth.cpp) and the pad functions (hmcmsynth_stream.cpp); holding,
# cutting and decoding frames is hf::speech2face::StreamingDecoder.
plugin_sources += files('gsthmcmsynth.cpp', 'hmcmsynth_stream.cpp')
