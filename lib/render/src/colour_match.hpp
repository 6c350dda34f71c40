// Colour that follows the footage's light (internal to lib/render): the
// pasted face takes its brightness, contrast and tint from the LUT rows of
// the training footage, so under other light it stands out darker or pinker
// than the skin around it. The footage's own skin next to the paste border is
// the reference: where the face meets the background both show the same
// skin, so a map fitted there carries the footage's light onto the face.
//
// The map is affine in YIQ with a luminance gain: Y' = a·Y + b, I' = I + dI,
// Q' = Q + dQ — what a global brightness/contrast change does (ffmpeg eq and
// GStreamer videobalance scale and shift luma and leave chroma). a and b are
// a total-least-squares line through the mean luminances of small cells of
// the border band (cell means, not pixels: the render is smoother than the
// footage, and per-pixel texture differences would bias the slope; the light
// across the face — brighter forehead, shaded jaw — spreads the means).
#pragma once

#include "hierface/core/landmark_scheme.hpp"
#include "hierface/render/compositor.hpp"

#include <opencv2/core.hpp>

namespace hf::render::detail {

struct ColourMap {
    double gain = 1.0;                                  // a
    Eigen::Vector3d offset = Eigen::Vector3d::Zero();   // b, dI, dQ
    int cells = 0;                                      // cells the fit used (0: no estimate)
};

// The map from the face's colours to the footage's, fitted over the face's
// border band: mask pixels (alpha > 0) within `band` px (face image) of the
// mask's edge, in cells of `cell` px, each compared with the pixel of `out`
// the similarity puts it on (nearest); footage pixels with a channel within 4
// of 0 or 255 are left out (clipped: their light is unknown). Cells need a
// third of their area in the band, clipped pixels not counted. Fewer than 6 cells: cells = 0 (no estimate). Too little spread of
// the cell luminances for a slope (< 3 grey levels s.d.): gain 1, offsets
// only. The gain is kept within [0.6, 1.6]. `mask`, `dist` are scratch.
ColourMap fitColourMap(const cv::Mat& faceRgba, const shape::Similarity& faceToOut, const cv::Mat& out,
                       ChannelOrder order, double band, double cell, cv::Mat& mask, cv::Mat& dist);

// faceRgba with the map applied to every pixel of alpha > 0, into `out`
// (CV_8UC4, saturated; alpha kept).
void applyColourMap(const cv::Mat& faceRgba, const ColourMap& map, cv::Mat& out);

}  // namespace hf::render::detail
