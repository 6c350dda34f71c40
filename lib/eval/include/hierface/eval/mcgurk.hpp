// The McGurk perceptual test (thesis chapter 12, docs/mcgurk.md): tuple
// tables, the stimulus manifest the web runner (web/mcgurk) plays, the
// runner's result files, the coding of open answers with the thesis's two
// schemes, and the analysis (McGurk rates by video type × size, per tuple
// and participant, the type × size repeated-measures ANOVA, the Turing
// block's detection rates against chance). File formats: docs/file-formats.md.
//
// A tuple is (dubbed audio word, source video word, expected McGurk word):
// "bat-vet-vat" plays the audio of "bat" over a video of "vet" and expects
// "vat". Answers are coded
//   any:      Audio when the answer is one of the tuple's audio spellings
//             (its audio word, homonyms and near misses), McGurk otherwise
//             — "a different word was heard" (thesis Table 12.2);
//   expected: Audio for the expected audio spellings only, McGurk for the
//             expected McGurk spellings (voicing ignored), Other for the
//             rest (Table 12.3).
// An answer matching none of a scheme's lists is also flagged `listed =
// false` so the experimenter can review new spellings.
//
// Errors: every file error is an hf::FormatError (hf::IoError when the file
// cannot be read) whose message starts "<file>:<line>: ".
//
// Thread safety: pure functions; the structs are plain values.
#pragma once

#include "hierface/eval/binomial_test.hpp"
#include "hierface/eval/rm_anova.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace hf::eval::mcgurk {

// ---- Answers --------------------------------------------------------------

// The comparable form of an answer or a spelling: ASCII letters in lower
// case, punctuation and symbols removed ("D." -> "d", " Bee! " -> "bee",
// "k-nock" -> "knock", "o'clock" -> "oclock"), blanks trimmed and runs of
// them collapsed to one space. Bytes >= 0x80 (non-ASCII UTF-8) are kept.
std::string normaliseAnswer(const std::string& raw);

// ---- Tuples ---------------------------------------------------------------

struct Tuple {
    std::string id;                    // "<audio>-<video>-<mcgurk>" unless the table names it
    std::string audio, video, mcgurk;  // normalised words
    bool practice = false;             // for the practice clips only, never a trial
    // Normalised spellings; each list holds its word (audio or mcgurk) too.
    std::vector<std::string> anyAudio, anyMcgurk, expectedAudio, expectedMcgurk;
    std::string source;  // where the tuple comes from (free text, for the report)
};

struct TupleTable {
    std::string name;  // the file it was read from
    std::vector<Tuple> tuples;
    // The tuple `id`, or null.
    const Tuple* find(const std::string& id) const;
};

// Parses a tuple table (tab-separated, docs/file-formats.md "McGurk tuple
// tables"); `name` labels errors. Throws hf::FormatError "<name>:<line>: ..."
// for a missing header or column, an empty word, a duplicate id, or a
// spelling that is audio and McGurk at once in one scheme (a contradiction
// the coding could not resolve). Ensures ids are unique and every list
// contains its word.
TupleTable parseTuples(const std::string& text, const std::string& name);
TupleTable loadTuples(const std::string& path);

enum class AnyCode { Audio, McGurk };
enum class ExpectedCode { Audio, McGurk, Other };

struct Coding {
    AnyCode any = AnyCode::Audio;
    bool anyListed = false;  // the answer is one of the any-scheme spellings
    ExpectedCode expected = ExpectedCode::Other;
    bool expectedListed = false;  // the answer is an expected audio or McGurk spelling
};

// Codes an answer (raw or normalised) for `tuple` with both schemes.
// Requires a non-empty normalised answer (a skipped clip is not coded; else
// hf::InvalidArgument).
Coding codeAnswer(const Tuple& tuple, const std::string& answer);

const char* toString(AnyCode c);
const char* toString(ExpectedCode c);

// ---- Manifest -------------------------------------------------------------

enum class VideoType { Real, Synthetic };
enum class Block {
    McGurk,  // "what word did you hear?": an open answer
    Turing,  // "real or computer generated?": a choice and a confidence 1-5
};

const char* toString(VideoType t);
const char* toString(Block b);

struct Stimulus {
    std::string id;  // unique in the manifest
    Block block = Block::McGurk;
    std::string tuple;  // the tuple id (McGurk block); empty for the Turing block
    VideoType type = VideoType::Real;
    std::string size;  // "<width>x<height>", e.g. "72x75"
    std::string file;  // relative to the manifest's folder, '/'-separated
    bool practice = false;
    std::string sentence;  // Turing block: what is said (optional, for the report)
};

struct Manifest {
    std::string title;
    std::string tuples;  // the tuple table the stimuli were made from (file name, informative)
    std::vector<Stimulus> stimuli;
};

// Parses a manifest (JSON, docs/file-formats.md "McGurk manifest").
// Throws hf::FormatError "<name>:<line>: ..." for invalid JSON, a missing or
// ill-typed field, a duplicate id, a size not "WxH", a practice stimulus in
// the Turing block, or an absolute file path or one with "..".
Manifest parseManifest(const std::string& text, const std::string& name);
Manifest loadManifest(const std::string& path);

// Checks the manifest against its tuple table: every McGurk stimulus names
// a tuple of `table`; practice stimuli use practice tuples and trials
// non-practice ones. Throws hf::DataError naming the stimulus.
void checkManifest(const Manifest& manifest, const TupleTable& table);

// The manifest as JSON (2-space indent, one stimulus per line), and as the
// script the page loads with <script src="manifest.js"> because browsers
// refuse fetch() of file:// URLs: "window.HIERFACE_MCGURK_MANIFEST = <json>;".
std::string manifestJson(const Manifest& manifest);
std::string manifestScript(const Manifest& manifest);

// ---- Presentation order (shared with web/mcgurk/mcgurk.js) -----------------

// FNV-1a (32 bit) of the UTF-8 bytes of `participant + "/" + block`
// ("trials" or "turing"); 0 is replaced by 0x9e3779b9 (xorshift needs a
// non-zero state).
std::uint32_t orderSeed(const std::string& participant, const std::string& block);

// A permutation of 0..n-1: Fisher–Yates from the last place down, place i
// swapped with j = floor(r · (i + 1) / 2^32), r the next xorshift32 value
// (13, 17, 5) from `seed`. The page computes the same permutation with the
// same integer steps, so an analysis can check the order a participant saw.
std::vector<int> seededOrder(std::uint32_t seed, int n);

// ---- Results --------------------------------------------------------------

struct TrialAnswer {
    int index = 0;  // presentation position, 0-based
    std::string stimulus, tuple, size;
    VideoType type = VideoType::Real;
    std::string answer;  // as typed
    bool skipped = false;  // no answer (empty, or the participant skipped)
    int replays = 0;
    int line = 0;  // where the trial starts in its file
};

struct TuringAnswer {
    int index = 0;
    std::string stimulus, size;
    VideoType type = VideoType::Real;  // the truth
    std::optional<VideoType> judged;   // the participant's call; empty = skipped
    int confidence = 0;                // 1 (guess) .. 5 (certain); 0 = not given
    int replays = 0;
    int line = 0;
};

struct ClosingAnswers {
    std::string noticed;            // "Did you notice anything about the videos ...?"
    std::string computerGenerated;  // "Could you tell that some of the videos were computer generated?" yes|no|unsure
    std::string computerGeneratedWhich;
    std::string replayUsed;  // "Did you use the replay button at all?" yes|no
};

struct Results {
    std::string file;  // the name given to the parser
    std::string participant;
    std::uint32_t seed = 0;  // orderSeed(participant, "trials") as the page wrote it
    std::vector<TrialAnswer> trials;
    std::vector<TuringAnswer> turing;
    ClosingAnswers closing;
};

// Parses one participant's results (the runner's JSON export,
// docs/file-formats.md "McGurk results"). Throws hf::FormatError
// "<name>:<line>: ..." for invalid JSON (the line of the parser's byte
// position), a wrong "format", a missing or ill-typed field (the line of the
// offending value), or a stimulus answered twice. A trial whose answer is
// empty or null, or marked "skipped", is kept with skipped = true.
Results parseResults(const std::string& text, const std::string& name);
Results loadResults(const std::string& path);

// ---- Analysis -------------------------------------------------------------

// Clip counts of one group of trials under one scheme. McGurk rate =
// mcgurk / answered (NaN with nothing answered).
struct Counts {
    int clips = 0, skipped = 0;
    int audio = 0, mcgurk = 0, other = 0;
    int unlisted = 0;  // answered, but not one of the scheme's spellings
    int answered() const { return audio + mcgurk + other; }
    double mcgurkRate() const;
};

struct SchemeCounts {
    Counts any, expected;
};

struct CellRow {  // one video type × size over all participants and tuples
    VideoType type = VideoType::Real;
    std::string size;
    SchemeCounts counts;
};

struct TupleRow {  // one tuple × type × size over all participants
    std::string tuple;
    VideoType type = VideoType::Real;
    std::string size;
    SchemeCounts counts;
};

struct ParticipantRow {
    std::string participant, file;
    SchemeCounts real, synthetic;
    int replays = 0;          // replay presses over all trials
    int missing = 0;          // manifest trials absent from the file (a run cut short)
    bool orderMatches = true;  // the trials came in seededOrder(seed) of the manifest's trials
    ClosingAnswers closing;
};

struct UnlistedAnswer {  // a normalised answer no list of its tuple holds
    std::string tuple, answer;
    int count = 0;
};

struct AnovaReport {
    RmAnova2 anova;  // A = type (real, synthetic), B = size (by area)
    // Participants left out because a type × size cell had no answered clip.
    std::vector<std::string> excluded;
    bool computed = false;  // false when fewer than 2 participants remain
};

struct TuringRow {  // one size (or "all") of the Turing block
    std::string size;
    int answered = 0, skipped = 0, correct = 0;
    int synthCalledComputer = 0, synthAnswered = 0;  // hits
    int realCalledComputer = 0, realAnswered = 0;    // false alarms
    double meanConfidence = 0;                       // NaN when no confidence was given
    BinomialTest test;                               // correct of answered against 0.5
};

struct Analysis {
    std::vector<std::string> sizes;  // the McGurk trials' sizes, smallest area first
    std::vector<CellRow> cells;      // type-major: real sizes..., synthetic sizes...
    std::vector<TupleRow> tuples;    // table order × type × size, only groups with clips
    std::vector<ParticipantRow> participants;  // in the order given
    std::vector<UnlistedAnswer> unlisted;      // by tuple then answer
    AnovaReport anovaAny, anovaExpected;       // on per-participant McGurk rates of each cell
    std::vector<TuringRow> turing;             // the Turing clips' sizes by area, then "all"; empty without a Turing block
    int skipped = 0;                           // skipped McGurk trials over all files
};

// Aggregates result files. `manifest` (optional) lets the analysis count
// trials a participant never reached and check the presentation order.
// Throws hf::FormatError "<file>:<line>: ..." for a trial naming a tuple
// the table lacks or a practice tuple.
Analysis analyse(const TupleTable& table, const std::vector<Results>& results, const Manifest* manifest = nullptr);

// ---- Report ---------------------------------------------------------------

// The analysis as JSON (docs/file-formats.md "McGurk analysis"): what
// reports/mcgurk.py plots and tabulates. Rates are fractions, NaN as null;
// `table` adds each tuple's words and source.
std::string analysisJson(const Analysis& analysis, const TupleTable& table);
// One row per tuple x type x size, and per participant x type, with the
// counts and McGurk rates of both schemes (RFC 4180, LF line ends).
std::string tupleRatesCsv(const Analysis& analysis);
std::string participantRatesCsv(const Analysis& analysis);

}  // namespace hf::eval::mcgurk
