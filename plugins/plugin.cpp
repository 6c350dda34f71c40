// The hierface GStreamer plugin: registers every element and nothing else.
#ifdef HAVE_CONFIG_H
#include "config.h"
#endif

#include <gst/gst.h>

#ifdef HF_HAVE_CLIPSRC
GST_ELEMENT_REGISTER_DECLARE(clipsrc);
#endif
#ifdef HF_HAVE_MFCC
GST_ELEMENT_REGISTER_DECLARE(mfcc);
#endif
#ifdef HF_HAVE_LANDMARKTRACK
GST_ELEMENT_REGISTER_DECLARE(landmarktrack);
#endif
#ifdef HF_HAVE_KEYFRAMESRC
GST_ELEMENT_REGISTER_DECLARE(keyframesrc);
#endif
#ifdef HF_HAVE_HIERRECON
GST_ELEMENT_REGISTER_DECLARE(hierrecon);
#endif
#ifdef HF_HAVE_BGCOMPOSE
GST_ELEMENT_REGISTER_DECLARE(bgcompose);
#endif
#ifdef HF_HAVE_HMCMSYNTH
GST_ELEMENT_REGISTER_DECLARE(hmcmsynth);
#endif

static gboolean plugin_init(GstPlugin* plugin)
{
    gboolean ok = FALSE;
#ifdef HF_HAVE_CLIPSRC
    ok |= GST_ELEMENT_REGISTER(clipsrc, plugin);
#endif
#ifdef HF_HAVE_MFCC
    ok |= GST_ELEMENT_REGISTER(mfcc, plugin);
#endif
#ifdef HF_HAVE_LANDMARKTRACK
    ok |= GST_ELEMENT_REGISTER(landmarktrack, plugin);
#endif
#ifdef HF_HAVE_KEYFRAMESRC
    ok |= GST_ELEMENT_REGISTER(keyframesrc, plugin);
#endif
#ifdef HF_HAVE_HIERRECON
    ok |= GST_ELEMENT_REGISTER(hierrecon, plugin);
#endif
#ifdef HF_HAVE_BGCOMPOSE
    ok |= GST_ELEMENT_REGISTER(bgcompose, plugin);
#endif
#ifdef HF_HAVE_HMCMSYNTH
    ok |= GST_ELEMENT_REGISTER(hmcmsynth, plugin);
#endif
    return ok;
}

GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, hierface,
                  "Hierarchical image-based talking heads: tracking, features, synthesis, rendering",
                  plugin_init, VERSION, "LGPL", "hierface", "hierface project")
