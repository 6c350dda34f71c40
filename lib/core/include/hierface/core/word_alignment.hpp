// Word alignments in GRID's format (align/<id>.align): one "start end word"
// line per segment, times in 1/25000 s, words including "sil" (silence) and
// "sp" (short pause). The evaluation uses them to find still stretches.
//
// Thread safety: pure functions.
#pragma once

#include <string>
#include <vector>

namespace hf {

struct AlignedWord {
    double start = 0.0, end = 0.0;  // seconds
    std::string word;
};

constexpr double kGridAlignUnitsPerSecond = 25000.0;

// Throws hf::IoError when the file cannot be read and hf::FormatError
// naming file:line for a malformed line or a segment that ends before it
// starts.
std::vector<AlignedWord> readWordAlignment(const std::string& path);

// Video frames k (times k / fps, 0 <= k < frames) inside segments whose word
// is `word`, at least `margin` frames in from each edge of the segment.
std::vector<int> framesOfWord(const std::vector<AlignedWord>& words, const std::string& word, double fps, int frames,
                              int margin);

}  // namespace hf
