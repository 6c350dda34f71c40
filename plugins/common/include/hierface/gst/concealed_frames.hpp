// Frames a decoder could not decode (issue 12): a clip cut in the middle of
// a group of pictures (GRID bbizzn) starts with P and B frames whose
// reference frames are missing. libav conceals the missing reference with
// flat mid grey (Y = 128, U = V = 128) and adds the frames' residuals to it,
// so the first frames are grey with ghosts of edges (bbizzn: 12 frames) —
// not a face, whatever a landmarker makes of them.
//
// clipsrc marks such frames GST_BUFFER_FLAG_CORRUPTED: every frame of the
// clip's leading run (before the first frame that is not concealment grey)
// that has at least kConcealedFraction of its pixels at exactly neutral grey
// (luma within 126..130, chroma exactly 128 — or R = G = B within 126..130
// in RGB formats). Natural footage has sensor noise and colour: it does not
// put a twentieth of a frame on one exact neutral value, and only the
// leading run is checked, so later grey walls are never marked.
#pragma once

#include <gst/video/video.h>

namespace hf::gst {

constexpr double kConcealedFraction = 0.05;

// The fraction of `frame`'s pixels (sampled on the chroma grid) at exact
// concealment grey, as above; 0 for formats that are neither YUV nor RGB
// with 8-bit components.
double concealedFraction(const GstVideoFrame* frame);

}  // namespace hf::gst
