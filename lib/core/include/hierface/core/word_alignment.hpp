// GRID word alignments (<id>.align): one "start end word" line per word or
// silence, times in 1/25000 s (GRID's audio sample clock), e.g.
//   0 23750 sil
//   23750 29500 bin
// The evaluation reads them to find where a speaker is still ("sil").
//
// Thread safety: pure functions.
#pragma once

#include <string>
#include <vector>

namespace hf {

// GRID's alignment clock: ticks per second.
inline constexpr double kAlignTicksPerSecond = 25000.0;

struct WordSegment {
    double start = 0.0;  // seconds
    double end = 0.0;    // seconds, > start
    std::string word;    // a word, "sil" or "sp"
};

// Parses alignment text; blank lines are skipped. `name` labels errors.
// Throws hf::FormatError (naming name:line) for a line that is not
// "start end word" with integer times, end <= start, or segments out of order.
std::vector<WordSegment> parseWordAlignment(const std::string& text, const std::string& name);

// Reads and parses a file (hf::IoError when it cannot be read).
std::vector<WordSegment> readWordAlignment(const std::string& path);

}  // namespace hf
