// `clipsrc`: the one media reader of hierface, as a GstBin (filesrc +
// decodebin) exposing sometimes pads "video" (video/x-raw) and "audio"
// (audio/x-raw). It sets ignore-scr=true on every mpegpsdemux inside the
// decoder (docs/platform.md: GRID .mpg timestamps jump otherwise) and posts one
// GST_ELEMENT_WARNING per stream when buffer timestamps are not
// contiguous. See clipsrc_bin.cpp for the element documentation.
//
// The element lives in the static glue library so that the command line
// can register it in-process (hf::gst::ensureInit) while the plugin
// registers the same code; the GType is shared between both copies.
#pragma once

#include <gst/gst.h>

G_BEGIN_DECLS

#define GST_TYPE_CLIP_SRC (gst_clip_src_get_type())
G_DECLARE_FINAL_TYPE(GstClipSrc, gst_clip_src, GST, CLIP_SRC, GstBin)

GST_ELEMENT_REGISTER_DECLARE(clipsrc);

G_END_DECLS
