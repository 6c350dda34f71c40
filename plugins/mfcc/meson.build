# The mfcc element: GObject glue (gstmfcc.cpp) over hf::audio, with the
# buffer production in mfcc_framing.cpp and the plain-C++ frame bookkeeping
# (Δ lookahead, CMN hold, speech PCA) in lib/audio (hf::audio::FeatureStream).
plugin_sources += files('gstmfcc.cpp', 'mfcc_framing.cpp')
