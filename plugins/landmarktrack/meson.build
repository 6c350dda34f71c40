plugin_sources += files('gstlandmarktrack.cpp')
