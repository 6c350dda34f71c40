// Planning the McGurk stimuli (docs/mcgurk.md "Making the stimuli"): which
// corpus sentence provides each tuple word, and which span of it each clip
// shows and plays. The command `hierface mcgurk stimuli` cuts and encodes
// what this plans; planning is kept here, free of media, so that it can be
// tested on alignments alone.
//
// A clip of tuple (audio A, video V) shows the video sentence of V from
// `pad` seconds before V's onset to `pad` seconds after the later of V's end
// and the end of A (placed at V's onset), clamped to the clip. It plays A's
// sentence from `audioFade` before A's onset to `audioFade` after its end,
// shifted so that A's onset falls on V's onset, silent elsewhere; the
// neighbouring words of A's sentence are never heard.
//
// Thread safety: pure functions.
#pragma once

#include "hierface/core/word_alignment.hpp"
#include "hierface/eval/mcgurk.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hf::eval::mcgurk {

// A corpus sentence as the planner sees it.
struct SentenceWords {
    std::string id;
    std::vector<WordSegment> words;  // its word alignment
    double duration = 0;             // the clip's length in seconds; <= 0: the alignment's end
};

// The alignment tokens that stand for a tuple word: the word itself and,
// for an English letter name, the single letter GRID's alignments use
// ("bee" -> {"bee", "b"}, "em" -> {"em", "m"}, "aitch" -> {"aitch", "h"}).
std::vector<std::string> alignmentTokens(const std::string& word);

struct WordSpan {
    std::string sentence;        // the sentence id
    std::string word, token;     // the tuple word and the token it is aligned as
    double start = 0, end = 0;   // seconds in the sentence
    double duration = 0;         // the sentence's length (SentenceWords::duration or its alignment's end)
};

// The first sentence of `sentences` (in their order) whose alignment holds
// one of alignmentTokens(word), at its first occurrence; nullopt when none does.
std::optional<WordSpan> findWord(const std::vector<SentenceWords>& sentences, const std::string& word);

struct CutOptions {
    double pad = 0.25;        // seconds of video context before and after the words
    double audioFade = 0.02;  // seconds of linear fade at each end of the played word
};

struct TupleCut {
    std::string tuple;                // the tuple id
    WordSpan video, audio;            // where the words come from
    double cutStart = 0, cutEnd = 0;  // the span of the video sentence shown, seconds
    double onset = 0;                 // both words' onset in the clip: video.start - cutStart
    double audioFrom = 0, audioTo = 0;  // the span of the audio sentence played
    double length() const { return cutEnd - cutStart; }
    // Where audio sentence time `t` falls in the clip.
    double clipTime(double t) const { return onset + (t - audio.start); }
};

// The cut of one tuple (see the top of the file). Requires non-negative
// options (else hf::InvalidArgument).
TupleCut planCut(const std::string& tuple, const WordSpan& video, const WordSpan& audio, const CutOptions& options);

// The cuts of every tuple of `table` (practice ones too), in table order.
// Throws hf::DataError with one sentence listing every word no sentence
// holds, each with the tuples that need it.
std::vector<TupleCut> planStimuli(const TupleTable& table, const std::vector<SentenceWords>& sentences,
                                  const CutOptions& options);

// The gain of the played audio at audio sentence time `t`: 1 inside the
// word, linear ramps of options.audioFade outside it, 0 beyond audioFrom..audioTo.
double audioGain(const TupleCut& cut, double t, const CutOptions& options);

}  // namespace hf::eval::mcgurk
