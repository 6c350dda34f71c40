// `keyframesrc`: appearance parameters from a keyframe file (and automatic
// blinking) at 50 Hz, as application/x-hierface-params.
#pragma once

#include <gst/base/gstbasesrc.h>

G_BEGIN_DECLS

#define GST_TYPE_KEYFRAME_SRC (gst_keyframe_src_get_type())
G_DECLARE_FINAL_TYPE(GstKeyframeSrc, gst_keyframe_src, GST, KEYFRAME_SRC, GstBaseSrc)

GST_ELEMENT_REGISTER_DECLARE(keyframesrc);

G_END_DECLS
