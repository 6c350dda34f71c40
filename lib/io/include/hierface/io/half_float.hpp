// IEEE 754 binary16 ("half", float16) bit patterns and float32, for the
// compact colour look-up tables (model/colour_lut.hpp, format 2): a table
// of PCA coefficients keeps 11 significant bits, a relative error of at
// most 2^-11 per value, for half the bytes of float32.
//
// Conversions are exact from half to float; float to half rounds to the
// nearest representable value, ties to even, overflowing to ±infinity
// (beyond 65 520 in magnitude) and keeping NaN a NaN.
#pragma once

#include <cstdint>
#include <cstring>

namespace hf::io {

inline float halfToFloat(std::uint16_t h)
{
    const std::uint32_t sign = static_cast<std::uint32_t>(h & 0x8000u) << 16;
    std::uint32_t exponent = (h >> 10) & 0x1fu, mantissa = h & 0x3ffu;
    std::uint32_t bits;
    if (exponent == 0x1fu) {
        bits = sign | 0x7f800000u | (mantissa << 13);  // infinity or NaN
    } else if (exponent != 0) {
        bits = sign | ((exponent + (127 - 15)) << 23) | (mantissa << 13);
    } else if (mantissa == 0) {
        bits = sign;  // ±0
    } else {
        // Subnormal: mantissa · 2^-24; normalise it for float32.
        int shift = 0;
        while (!(mantissa & 0x400u)) {
            mantissa <<= 1;
            ++shift;
        }
        bits = sign | (static_cast<std::uint32_t>(127 - 15 + 1 - shift) << 23) | ((mantissa & 0x3ffu) << 13);
    }
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
}

inline std::uint16_t floatToHalf(float value)
{
    std::uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    const auto sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
    const std::uint32_t magnitude = bits & 0x7fffffffu;
    if (magnitude > 0x7f800000u) return static_cast<std::uint16_t>(sign | 0x7e00u);  // NaN
    // 65 520 = the largest half (65 504) plus half its last step: rounds up.
    if (magnitude >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);
    if (magnitude < 0x38800000u) {
        // Below 2^-14: a subnormal half (or 0) counts steps of 2^-24. Scale
        // exactly (by a power of two) and round the step count, ties to even.
        float m;
        std::memcpy(&m, &magnitude, sizeof m);
        const float steps = m * 16777216.0f;  // exact: a power-of-two scale
        auto whole = static_cast<std::uint32_t>(steps);
        const float rest = steps - static_cast<float>(whole);
        if (rest > 0.5f || (rest == 0.5f && (whole & 1u))) ++whole;
        return static_cast<std::uint16_t>(sign | whole);  // whole == 0x400 is the smallest normal: still right
    }
    // Normal: rebias the exponent, keep 10 mantissa bits, round the 13
    // dropped bits to nearest, ties to the even result.
    const std::uint32_t dropped = magnitude & 0x1fffu;
    std::uint32_t half = ((magnitude >> 13) - ((127u - 15u) << 10)) & 0xffffu;
    if (dropped > 0x1000u || (dropped == 0x1000u && (half & 1u))) ++half;  // may carry into the exponent: right too
    return static_cast<std::uint16_t>(sign | half);
}

}  // namespace hf::io
