#include "hierface/eval/judge.hpp"

#include <cmath>
#include <cstdio>

namespace hf::eval {

namespace {

std::string jsonString(const std::string& s)
{
    std::string out = "\"";
    for (const unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else if (c < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", c);
            out += buf;
        } else {
            out += static_cast<char>(c);
        }
    }
    return out + "\"";
}

// JSON has no NaN: an undefined figure is null.
std::string number(double v, const char* format)
{
    if (!std::isfinite(v)) return "null";
    char buf[32];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}

}  // namespace

std::string toJsonLine(const JudgeResult& r, const std::string& truthName, const std::string& synthName)
{
    std::string s = "{\"truth\":" + jsonString(truthName) + ",\"synth\":" + jsonString(synthName);
    s += ",\"frames\":" + std::to_string(r.frames);
    s += ",\"r0\":" + number(r.r0, "%.4f");
    s += ",\"lag\":" + (std::isnan(r.rLag) ? std::string("null") : std::to_string(r.lag));
    s += ",\"r_lag\":" + number(r.rLag, "%.4f");
    s += ",\"lmd\":" + number(r.lmd, "%.6f");
    s += ",\"truth_frames\":" + std::to_string(r.truthFrames);
    s += ",\"synth_frames\":" + std::to_string(r.synthFrames);
    s += ",\"valid\":" + std::to_string(r.valid);
    s += ",\"eye_px\":" + number(r.eyePx, "%.2f");
    return s + "}";
}

}  // namespace hf::eval
