// libFuzzer target: the landmark file parser must reject any malformed input
// with hf::FormatError and never crash, hang or accept inconsistent data.
#include "hierface/core/error.hpp"
#include "hierface/core/landmark_file.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const auto track = hf::parseLandmarkText(text, "fuzz");
        // Whatever parses must re-format and re-parse to the same content.
        const auto again = hf::parseLandmarkText(hf::formatLandmarkText(track), "fuzz2");
        if (again.frames.size() != track.frames.size()) std::abort();
        for (const auto& f : track.frames)
            if (f.hasFace() && !f.points.allFinite()) std::abort();
    } catch (const hf::FormatError&) {
    }
    return 0;
}
