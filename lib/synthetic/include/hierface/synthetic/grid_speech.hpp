// GRID-grammar sentences spoken by espeak-ng, one word at a time, so the
// word alignment of every synthetic clip is exact by construction.
#pragma once

#include "hierface/synthetic/rng.hpp"

#include <array>
#include <map>
#include <string>
#include <tuple>
#include <vector>

namespace hf::synthetic {

// command colour preposition letter digit adverb, e.g. "bin blue at f two
// now"; the id spells the initials (digit as a numeral): "bbaf2n".
struct GridSentence {
    std::array<std::string, 6> words;

    std::string id() const;
    std::string text() const;
};

// A sentence drawn uniformly from the grammar (letters a-z without w).
GridSentence randomSentence(Rng& rng);

// Parses an id like "bbaf2n" back into its sentence; throws
// hf::InvalidArgument when the id does not spell a GRID sentence.
GridSentence sentenceFromId(const std::string& id);

// One line of a GRID .align file; times in 1/25000 s.
struct AlignSegment {
    long start = 0;
    long end = 0;
    std::string word;  // a sentence word, "sil" or "sp"
};

// "start end word" lines, as in GRID's align/<id>.align.
std::string formatAlign(const std::vector<AlignSegment>& segments);

// Runs the espeak-ng program (a subprocess per word; results cached).
// Not thread-safe: one instance per thread.
class Espeak {
public:
    // Throws hf::IoError when espeak-ng is not on PATH.
    explicit Espeak(std::string voice = "en");
    ~Espeak();
    Espeak(const Espeak&) = delete;
    Espeak& operator=(const Espeak&) = delete;

    // Mono samples of `text` at `speedWpm` words per minute and pitch
    // 0-99; *rate receives the sample rate (22050 for espeak-ng).
    // Throws hf::IoError when espeak-ng fails.
    const std::vector<float>& speak(const std::string& text, int speedWpm, int pitch, int* rate);

    // Full path of espeak-ng on PATH, or "" when absent.
    static std::string findExecutable();

private:
    std::string exe_, voice_, tmpDir_;
    std::map<std::tuple<std::string, int, int>, std::pair<int, std::vector<float>>> cache_;
};

struct UtteranceOptions {
    int sampleRate = 44100;
    double duration = 3.0;         // whole clip, seconds
    int speedWpm = 230;            // starting speed (GRID speakers are fast)
    int pitch = 38;                // espeak pitch 0-99 (a male voice)
    double minLeadSilence = 0.3;   // seconds of "sil" before the first word
    double maxLeadSilence = 0.8;
    double minTrailSilence = 0.3;
    double peakDb = -14.0;         // loudest 40 ms RMS after normalisation
};

struct Utterance {
    std::vector<float> audio;  // mono, exactly duration * sampleRate samples
    int sampleRate = 0;
    std::vector<AlignSegment> align;  // covers [0, duration] without gaps
    int speedWpm = 0;                 // speed finally used
};

// Speaks the words separately, trims their silences, joins them with
// seeded pauses ("sp", 30-100 ms, between about a third of the word
// pairs), per-word level jitter (+-2 dB) and lead/trail silence. Every
// boundary lies on a 10 ms grid, so the .align times (1/25000 s) and the
// sample positions agree exactly. When the speech does not fit, the speed
// is raised and the words re-synthesised.
// Throws hf::IoError (espeak-ng) or hf::DataError (cannot fit even at 450 wpm).
Utterance speakSentence(const GridSentence& s, Espeak& espeak, const UtteranceOptions& options, Rng& rng);

}  // namespace hf::synthetic
