// The figures of one resynthesised clip (`hierface resynth`, its --psnr
// JSON line): frame counts, face PSNR (face_psnr.hpp) and upper-face SSIM
// (ssim.hpp) over the frames whose face was replaced, the PSNR of other
// videos of the clip over the same masks (--compare), and how far the
// detail look-ups (render/reconstructor.hpp DetailUse) were from the
// stored frames they used.
//
// Thread safety: value types and pure functions.
#pragma once

#include "hierface/stats/summary.hpp"

#include <string>
#include <vector>

namespace hf::eval {

struct ComparedVideo {
    std::string path;
    std::vector<double> psnr;  // dB, per measured frame (the resynthesis' masks)
};

struct ResynthFigures {
    long frames = 0;       // video frames of the clip
    long noFace = 0;       // of them, copied through without a usable face
    long undecodable = 0;  // of those, not decodable (before the first key frame)
    std::vector<double> psnr, upperSsim;  // per frame measured (finite values only)
    std::vector<ComparedVideo> compared;
    long detailUses = 0;   // node-frames that added a stored detail frame
    double detailDistance = 0.0, detailWeight = 0.0;  // their sums

    void addDetailUse(double distance, double weight);
    double meanDetailDistance() const;  // NaN without a use
    double meanDetailWeight() const;    // NaN without a use
};

// How the clip was resynthesised, for the JSON line.
struct ResynthSettings {
    std::string clip, output, photometric;
    bool parent = true, filter = true, scaleFit = true, colourMatch = true, meanFace = false;
    double seconds = 0.0;  // wall time
};

// One JSON object on one line (no newline), fields in this order: clip,
// output, frames, face_frames, no_face, undecodable, psnr_mean, psnr_min,
// upper_ssim_mean, upper_ssim_min, parent, filter, photometric, scale_fit,
// colour_match, mean_face, seconds, and compare (an array of {video,
// psnr_mean, psnr_min}) when videos were compared. Figures are rounded to
// 3 decimals, a figure without frames is null; names are escaped as JSON
// strings (bytes that are not UTF-8 replaced).
std::string toJsonLine(const ResynthFigures& figures, const ResynthSettings& settings);

}  // namespace hf::eval
