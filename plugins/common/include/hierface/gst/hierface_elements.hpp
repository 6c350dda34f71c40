// The hierface GStreamer elements inside the command line's own process
// (hierface redub builds its pipeline in-process): from the registry when
// GST_PLUGIN_PATH names the plugin's folder, else the plugin file beside
// the executable in a build tree (../plugins) or in the install folder.
#pragma once

namespace hf::gst {

// Makes mfcc, hmcmsynth, hierrecon and bgcompose creatable with
// gst_element_factory_make. Throws hf::IoError (one sentence: where it
// looked) when the plugin cannot be found or loaded. Thread-safe.
void requireHierfaceElements();

}  // namespace hf::gst
