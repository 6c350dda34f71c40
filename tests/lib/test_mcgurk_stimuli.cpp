// Tests for the planning of the McGurk stimuli (lib/eval mcgurk_stimuli.hpp)
// on hand-written GRID-style alignments: letter names found as GRID's
// letters, the first sentence in the given order chosen, the cut padded and
// clamped to the clip, the audio word placed at the video word's onset with
// its fades, the clip lengthened for a longer audio word, and one error
// listing every missing word with the tuples needing it.
#include "hierface/core/error.hpp"
#include "hierface/eval/mcgurk_stimuli.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace hf::eval::mcgurk {
namespace {

// "bin blue at <letter> two now" with GRID's timing of bbaf2n.align
// (1/25000 s ticks), the letter at 1.42-1.64 s, the clip 3 s long.
SentenceWords gridSentence(const std::string& id, const std::string& letter)
{
    const std::string text = "0 23750 sil\n23750 29500 bin\n29500 34000 blue\n34000 35500 at\n35500 41000 " + letter +
                             "\n41000 47250 two\n47250 53000 now\n53000 75000 sil\n";
    return {id, parseWordAlignment(text, id + ".align"), 3.0};
}

TupleTable table(const std::string& rows)
{
    return parseTuples("id\taudio\tvideo\tmcgurk\trole\tany_audio\tany_mcgurk\texpected_audio\texpected_mcgurk\tsource\n" +
                           rows,
                       "t.tsv");
}

TEST(McGurkStimuli, LetterNamesAreLookedUpAsGridLetters)
{
    EXPECT_EQ(alignmentTokens("bee"), (std::vector<std::string>{"bee", "b"}));
    EXPECT_EQ(alignmentTokens("Em"), (std::vector<std::string>{"em", "m"}));
    EXPECT_EQ(alignmentTokens("aitch"), (std::vector<std::string>{"aitch", "h"}));
    EXPECT_EQ(alignmentTokens("bat"), (std::vector<std::string>{"bat"}));
    const auto w = findWord({gridSentence("bbab2n", "b")}, "bee");
    ASSERT_TRUE(w);
    EXPECT_EQ(w->sentence, "bbab2n");
    EXPECT_EQ(w->token, "b");
    EXPECT_DOUBLE_EQ(w->start, 1.42);
    EXPECT_DOUBLE_EQ(w->end, 1.64);
    EXPECT_DOUBLE_EQ(w->duration, 3.0);
    // Words of other slots are found too ("blue").
    EXPECT_TRUE(findWord({gridSentence("x", "b")}, "blue"));
    EXPECT_FALSE(findWord({gridSentence("x", "b")}, "gee"));
}

TEST(McGurkStimuli, TheFirstSentenceInTheGivenOrderProvidesTheWord)
{
    const std::vector<SentenceWords> s = {gridSentence("bbaf2n", "f"), gridSentence("bbag2n", "g"),
                                          gridSentence("lbag9a", "g")};
    EXPECT_EQ(findWord(s, "gee")->sentence, "bbag2n");
    EXPECT_EQ(findWord({s[2], s[1]}, "gee")->sentence, "lbag9a");
}

TEST(McGurkStimuli, CutIsPaddedClampedAndTheAudioWordStartsAtTheVideoOnset)
{
    const WordSpan video = *findWord({gridSentence("v", "g")}, "gee");  // 1.42-1.64
    WordSpan audio = video;
    audio.sentence = "a";
    audio.start = 2.0;
    audio.end = 2.2;  // shorter than the video word
    CutOptions o;
    o.pad = 0.25;
    o.audioFade = 0.02;
    const TupleCut c = planCut("bee-gee-dee", video, audio, o);
    EXPECT_DOUBLE_EQ(c.cutStart, 1.17);
    EXPECT_DOUBLE_EQ(c.cutEnd, 1.89);
    EXPECT_NEAR(c.onset, 0.25, 1e-12);
    EXPECT_NEAR(c.clipTime(audio.start), 0.25, 1e-12);  // both words begin together
    EXPECT_DOUBLE_EQ(c.audioFrom, 1.98);
    EXPECT_DOUBLE_EQ(c.audioTo, 2.22);
    EXPECT_DOUBLE_EQ(audioGain(c, 2.1, o), 1.0);
    EXPECT_NEAR(audioGain(c, 1.99, o), 0.5, 1e-9);  // half way up the fade before the word
    EXPECT_NEAR(audioGain(c, 2.21, o), 0.5, 1e-9);
    EXPECT_DOUBLE_EQ(audioGain(c, 1.95, o), 0.0);  // the neighbouring word is never heard
    EXPECT_DOUBLE_EQ(audioGain(c, 2.3, o), 0.0);

    // A word near the clip's start and end: the padding is clamped.
    WordSpan early = video;
    early.start = 0.1;
    early.end = 2.9;
    const TupleCut e = planCut("t", early, audio, o);
    EXPECT_DOUBLE_EQ(e.cutStart, 0.0);
    EXPECT_DOUBLE_EQ(e.cutEnd, 3.0);
    EXPECT_NEAR(e.onset, 0.1, 1e-12);
    // The audio cannot start before the clip does: from audio time start - onset.
    o.audioFade = 0.5;
    EXPECT_NEAR(planCut("t", early, audio, o).audioFrom, 1.9, 1e-12);
}

TEST(McGurkStimuli, ALongerAudioWordLengthensTheClip)
{
    const WordSpan video = *findWord({gridSentence("v", "n")}, "en");  // 1.42-1.64
    WordSpan audio = video;
    audio.start = 0.5;
    audio.end = 1.0;  // 0.5 s, 0.28 s longer than the video word
    const TupleCut c = planCut("em-en-en", video, audio, CutOptions{0.1, 0.0});
    EXPECT_NEAR(c.cutEnd, 1.42 + 0.5 + 0.1, 1e-12);
    EXPECT_DOUBLE_EQ(c.audioTo, 1.0);
}

TEST(McGurkStimuli, PlansEveryTupleOrListsEveryMissingWordOnce)
{
    const std::vector<SentenceWords> s = {gridSentence("bbab2n", "b"), gridSentence("bbag2n", "g")};
    const TupleTable ok = table("bee-gee-dee\tbee\tgee\tdee\ttrial\tb\td\tb\td\tx\n");
    const auto cuts = planStimuli(ok, s, {});
    ASSERT_EQ(cuts.size(), 1u);
    EXPECT_EQ(cuts[0].video.sentence, "bbag2n");
    EXPECT_EQ(cuts[0].audio.sentence, "bbab2n");

    const TupleTable bad = table("bee-vee-vee\tbee\tvee\tvee\ttrial\tb\tv\tb\tv\tx\n"
                                 "pee-kay-tee\tpee\tkay\ttee\ttrial\tp\tt\tp\tt\tx\n"
                                 "em-gee-en\tem\tgee\ten\tpractice\tm\tn\tm\tn\tx\n"
                                 "pee-vee-tee\tpee\tvee\ttee\ttrial\tp\tt\tp\tt\tx\n");
    // In table order, each tuple's video word before its audio word.
    try {
        planStimuli(bad, s, {});
        FAIL() << "expected a DataError";
    } catch (const DataError& e) {
        EXPECT_STREQ(e.what(), "t.tsv: no sentence of the corpus says 'vee' (bee-vee-vee, pee-vee-tee), 'kay' "
                               "(pee-kay-tee), 'pee' (pee-kay-tee, pee-vee-tee) and 'em' (em-gee-en) (the words are "
                               "looked up in 2 word alignments; letter names as GRID's letters).");
    }
}

}  // namespace
}  // namespace hf::eval::mcgurk
