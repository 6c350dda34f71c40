// Checks of option values that many Options structs share, with one wording
// for their messages ("PCA blockSize 0 must be at least 1.").
//
// Thread safety: pure functions.
#pragma once

#include "hierface/core/error.hpp"

#include <string>

namespace hf {

// Throws hf::InvalidArgument "<what> <value> must be at least <min>." when
// value < min.
inline void requireAtLeast(long long value, long long min, const std::string& what)
{
    if (value < min)
        throw InvalidArgument(what + " " + std::to_string(value) + " must be at least " + std::to_string(min) + ".");
}

// Throws hf::InvalidArgument "<what> <value> is outside (0, 1]." unless
// 0 < value <= 1 (NaN included).
inline void requireFraction(double value, const std::string& what)
{
    if (!(value > 0.0 && value <= 1.0))
        throw InvalidArgument(what + " " + std::to_string(value) + " is outside (0, 1].");
}

}  // namespace hf
