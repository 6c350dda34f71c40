#include "hierface/eval/judge.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace hf::eval {

namespace {

using Json = nlohmann::ordered_json;  // fields in the documented order

// `v` rounded to `decimals` places (the figures the judge reports); JSON has
// no NaN: an undefined figure is null.
Json rounded(double v, int decimals)
{
    if (!std::isfinite(v)) return nullptr;
    const double scale = std::pow(10.0, decimals);
    return std::round(v * scale) / scale;
}

}  // namespace

std::string toJsonLine(const JudgeResult& r, const std::string& truthName, const std::string& synthName,
                       const DetailResult* detail)
{
    Json j;
    j["truth"] = truthName;
    j["synth"] = synthName;
    j["frames"] = r.frames;
    j["r0"] = rounded(r.r0, 4);
    j["lag"] = std::isnan(r.rLag) ? Json(nullptr) : Json(r.lag);
    j["r_lag"] = rounded(r.rLag, 4);
    j["lmd"] = rounded(r.lmd, 6);
    j["truth_frames"] = r.truthFrames;
    j["synth_frames"] = r.synthFrames;
    j["valid"] = r.valid;
    j["eye_px"] = rounded(r.eyePx, 2);
    j["sharp_mouth"] = detail ? rounded(detail->sharpMouth, 4) : Json(nullptr);
    j["sharp_face"] = detail ? rounded(detail->sharpFace, 4) : Json(nullptr);
    j["flicker"] = detail ? rounded(detail->flicker, 4) : Json(nullptr);
    j["still_pairs"] = detail ? Json(detail->stillPairs) : Json(nullptr);
    // File names need not be UTF-8: replace invalid bytes rather than throw.
    return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace hf::eval
