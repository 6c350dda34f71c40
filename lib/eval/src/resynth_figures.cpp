#include "hierface/eval/resynth_figures.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>

namespace hf::eval {

namespace {

using Json = nlohmann::ordered_json;  // fields in the documented order

// The 3 decimals the line has always carried; JSON has no NaN: null.
Json rounded(double v)
{
    if (!std::isfinite(v)) return nullptr;
    return std::round(v * 1000.0) / 1000.0;
}

}  // namespace

void ResynthFigures::addDetailUse(double distance, double weight)
{
    detailDistance += distance;
    detailWeight += weight;
    ++detailUses;
}

double ResynthFigures::meanDetailDistance() const
{
    return detailUses ? detailDistance / static_cast<double>(detailUses) : std::numeric_limits<double>::quiet_NaN();
}

double ResynthFigures::meanDetailWeight() const
{
    return detailUses ? detailWeight / static_cast<double>(detailUses) : std::numeric_limits<double>::quiet_NaN();
}

std::string toJsonLine(const ResynthFigures& f, const ResynthSettings& s)
{
    const stats::Summary psnr = stats::summarise(f.psnr), ssim = stats::summarise(f.upperSsim);
    Json j;
    j["clip"] = s.clip;
    j["output"] = s.output;
    j["frames"] = f.frames;
    j["face_frames"] = f.psnr.size();
    j["no_face"] = f.noFace;
    j["undecodable"] = f.undecodable;
    j["psnr_mean"] = rounded(psnr.mean);
    j["psnr_min"] = rounded(psnr.min);
    j["upper_ssim_mean"] = rounded(ssim.mean);
    j["upper_ssim_min"] = rounded(ssim.min);
    j["parent"] = s.parent;
    j["filter"] = s.filter;
    j["photometric"] = s.photometric;
    j["scale_fit"] = s.scaleFit;
    j["colour_match"] = s.colourMatch;
    j["mean_face"] = s.meanFace;
    j["seconds"] = rounded(s.seconds);
    if (!f.compared.empty()) {
        Json& compare = j["compare"] = Json::array();
        for (const auto& c : f.compared) {
            const stats::Summary cs = stats::summarise(c.psnr);
            compare.push_back({{"video", c.path}, {"psnr_mean", rounded(cs.mean)}, {"psnr_min", rounded(cs.min)}});
        }
    }
    // File names need not be UTF-8: replace invalid bytes rather than throw.
    return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace hf::eval
