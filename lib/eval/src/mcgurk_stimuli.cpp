// Planning the McGurk stimuli (mcgurk_stimuli.hpp).
#include "hierface/eval/mcgurk_stimuli.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <cctype>
#include <map>

namespace hf::eval::mcgurk {

namespace {

// English letter names as tuple tables spell them; GRID aligns a letter as
// the bare letter ("bin blue at f two now").
const std::map<std::string, char>& letterNames()
{
    static const std::map<std::string, char> names = {
        {"ay", 'a'},  {"bee", 'b'}, {"cee", 'c'}, {"see", 'c'},   {"dee", 'd'},   {"ee", 'e'},  {"ef", 'f'},
        {"eff", 'f'}, {"gee", 'g'}, {"aitch", 'h'}, {"eye", 'i'}, {"jay", 'j'},   {"kay", 'k'}, {"el", 'l'},
        {"ell", 'l'}, {"em", 'm'},  {"en", 'n'},  {"oh", 'o'},    {"pee", 'p'},   {"cue", 'q'}, {"ar", 'r'},
        {"es", 's'},  {"ess", 's'}, {"tee", 't'}, {"you", 'u'},   {"vee", 'v'},   {"ex", 'x'},  {"why", 'y'},
        {"zed", 'z'}, {"zee", 'z'},
    };
    return names;
}

std::string lower(std::string s)
{
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

double sentenceLength(const SentenceWords& s)
{
    if (s.duration > 0) return s.duration;
    return s.words.empty() ? 0.0 : s.words.back().end;
}

}  // namespace

std::vector<std::string> alignmentTokens(const std::string& word)
{
    std::vector<std::string> tokens{lower(word)};
    const auto it = letterNames().find(tokens.front());
    if (it != letterNames().end()) tokens.push_back(std::string(1, it->second));
    return tokens;
}

std::optional<WordSpan> findWord(const std::vector<SentenceWords>& sentences, const std::string& word)
{
    const std::vector<std::string> tokens = alignmentTokens(word);
    for (const SentenceWords& s : sentences)
        for (const WordSegment& w : s.words) {
            const std::string t = lower(w.word);
            if (std::find(tokens.begin(), tokens.end(), t) == tokens.end()) continue;
            return WordSpan{s.id, word, w.word, w.start, w.end, sentenceLength(s)};
        }
    return std::nullopt;
}

TupleCut planCut(const std::string& tuple, const WordSpan& video, const WordSpan& audio, const CutOptions& o)
{
    if (!(o.pad >= 0) || !(o.audioFade >= 0)) throw InvalidArgument("McGurk cut: padding and fade must be >= 0.");
    TupleCut c;
    c.tuple = tuple;
    c.video = video;
    c.audio = audio;
    // The audio word may outlast the video word ("em" over "en"): the clip
    // then shows the video sentence on until the audio word has ended.
    const double wordsEnd = std::max(video.end, video.start + (audio.end - audio.start));
    c.cutStart = std::max(0.0, video.start - o.pad);
    c.cutEnd = std::min(video.duration, wordsEnd + o.pad);
    c.onset = video.start - c.cutStart;
    // Only the audio word is played (its neighbours would be heard as
    // words), clamped to its sentence and to what lands inside the clip.
    c.audioFrom = std::max({0.0, audio.start - o.audioFade, audio.start - c.onset});
    c.audioTo = std::min({audio.duration, audio.end + o.audioFade, audio.start + (c.length() - c.onset)});
    return c;
}

double audioGain(const TupleCut& c, double t, const CutOptions& o)
{
    if (t < c.audioFrom || t > c.audioTo) return 0.0;
    if (t >= c.audio.start && t <= c.audio.end) return 1.0;
    if (o.audioFade <= 0) return 0.0;
    const double away = t < c.audio.start ? c.audio.start - t : t - c.audio.end;
    return std::clamp(1.0 - away / o.audioFade, 0.0, 1.0);
}

std::vector<TupleCut> planStimuli(const TupleTable& table, const std::vector<SentenceWords>& sentences,
                                  const CutOptions& options)
{
    std::map<std::string, std::optional<WordSpan>> found;  // by word
    std::vector<std::pair<std::string, std::vector<std::string>>> missing;  // word, tuples, in table order
    auto lookUp = [&](const std::string& word, const std::string& tuple) -> const WordSpan* {
        auto it = found.find(word);
        if (it == found.end()) it = found.emplace(word, findWord(sentences, word)).first;
        if (it->second) return &*it->second;
        auto m = std::find_if(missing.begin(), missing.end(), [&](const auto& x) { return x.first == word; });
        if (m == missing.end()) m = missing.insert(missing.end(), {word, {}});
        if (std::find(m->second.begin(), m->second.end(), tuple) == m->second.end()) m->second.push_back(tuple);
        return nullptr;
    };
    std::vector<TupleCut> cuts;
    for (const Tuple& t : table.tuples) {
        const WordSpan* video = lookUp(t.video, t.id);
        const WordSpan* audio = lookUp(t.audio, t.id);
        if (video && audio) cuts.push_back(planCut(t.id, *video, *audio, options));
    }
    if (!missing.empty()) {
        std::string list;
        for (size_t k = 0; k < missing.size(); ++k) {
            list += (k ? (k + 1 == missing.size() ? " and '" : ", '") : "'") + missing[k].first + "' (";
            for (size_t j = 0; j < missing[k].second.size(); ++j) list += (j ? ", " : "") + missing[k].second[j];
            list += ")";
        }
        throw DataError(table.name + ": no sentence of the corpus says " + list + " (the words are looked up in " +
                        std::to_string(sentences.size()) + " word alignments; letter names as GRID's letters).");
    }
    return cuts;
}

}  // namespace hf::eval::mcgurk
