# clipsrc is implemented in the shared glue (plugins/common/src/clipsrc_bin.cpp)
# because the command line registers it in-process (hf::gst::ensureInit); the
# plugin only registers it, so there is nothing to add to plugin_sources here.
