// lib/speech2face training from clips, with the clips' audio made up here
// (noise bursts) instead of read: which training clips are present, the
// utterances paired from a model's stored c and speech features (c
// resampled to 50 Hz, NaN where the model found no face), and the /speech
// fit policy (standardised PCA, kept when the file has one).
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/speech2face/clip_training.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace hf;
using namespace hf::speech2face;

namespace {

// Clips "a" (4 video frames, frame 2 without a face: not in the corpus
// table) and "b" (3 frames) at 25 Hz. Node 0 has c = 10 × frame (+100 for
// b), node 1 has c = -frame.
model::SpeakerModel twoClipModel()
{
    model::SpeakerModel m;
    m.corpus.fps = 25.0;
    m.corpus.clipIds = {"a", "b"};
    m.corpus.clipFrames = {4, 3};
    m.corpus.frameClip = {0, 0, 0, 1, 1, 1};
    m.corpus.frameIndex = {0, 1, 3, 0, 1, 2};
    io::RowMatrix<float> c0(6, 1), c1(6, 1);
    for (int r = 0; r < 6; ++r) {
        c0(r, 0) = static_cast<float>(10 * m.corpus.frameIndex[r] + 100 * m.corpus.frameClip[r]);
        c1(r, 0) = static_cast<float>(-m.corpus.frameIndex[r]);
    }
    m.nodes.resize(2);
    m.nodes[0].name = "mouth";
    m.nodes[0].trainingParamsTable = io::LazyTable<float>(io::FloatTable(c0));
    m.nodes[1].name = "jaw";
    m.nodes[1].trainingParamsTable = io::LazyTable<float>(io::FloatTable(c1));
    return m;
}

std::vector<ClipEntry> clips(const std::vector<std::string>& ids)
{
    std::vector<ClipEntry> out;
    for (const auto& id : ids) out.push_back({id, "/clips/" + id + ".mpg", ""});
    return out;
}

// Half a second of noise whose loudness and colour depend on the clip, so
// the speech PCA has something to find; records what it was asked for.
struct FakeAudio {
    std::vector<std::string> read;
    std::vector<int> rates;
    ClipAudio callback()
    {
        return [this](const ClipEntry& clip, int rate) {
            read.push_back(clip.id);
            rates.push_back(rate);
            std::mt19937 rng(static_cast<unsigned>(clip.id[0]));
            std::normal_distribution<float> n(0.0f, 1.0f);
            std::vector<float> s(static_cast<size_t>(rate / 2));
            float last = 0;
            for (size_t i = 0; i < s.size(); ++i) {
                const float gain = 0.05f + 0.2f * static_cast<float>((i / 800) % 3);
                last = 0.7f * last + gain * n(rng);
                s[i] = last;
            }
            return s;
        };
    }
};

const audio::SpeechModel& speechModel()
{
    static const audio::SpeechModel m = [] {
        FakeAudio audio;
        return fitSpeechModel(clips({"a", "b", "c"}), SpeechNormalisation{}, audio.callback());
    }();
    return m;
}

}  // namespace

TEST(ClipTraining, FindsTheModelsTrainingClipsAndNamesAMissingOne)
{
    const auto m = twoClipModel();
    const auto found = trainingClipsOf(m, clips({"b", "x", "a"}));
    ASSERT_EQ(found.size(), 2u);
    EXPECT_EQ(found[0].id, "a");  // the model's order
    EXPECT_EQ(found[1].videoPath, "/clips/b.mpg");
    try {
        trainingClipsOf(m, clips({"a", "x"}));
        FAIL() << "clip b is missing";
    } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("clip b,"), std::string::npos) << e.what();
    }
    const auto among = trainingClipsAmong(m, clips({"x", "b"}));
    ASSERT_EQ(among.size(), 1u);
    EXPECT_EQ(among[0].id, "b");
    EXPECT_THROW(trainingClipsAmong(m, clips({"x"})), DataError);
}

TEST(ClipTraining, PairsSpeechWithTheStoredAppearanceAt50Hz)
{
    const auto m = twoClipModel();
    const auto& speech = speechModel();
    const int D = speech.featureDims();
    const std::vector<Eigen::MatrixXf> features = {Eigen::MatrixXf::Random(8, D), Eigen::MatrixXf::Random(5, D)};
    const auto u = trainingUtterances(m, {1, 0}, {"a", "b"}, features, speech);
    ASSERT_EQ(u.size(), 2u);
    EXPECT_EQ(u[1].id, "b");
    EXPECT_TRUE(u[0].speech.isApprox(speech.apply(features[0])));
    ASSERT_EQ(u[0].appearance.rows(), 8);
    ASSERT_EQ(u[0].appearance.cols(), 2);
    // Speech frame j starts at video frame j/2; frame 2 of clip a has no
    // face, so every speech frame that touches it is invalid.
    const double mouth[8] = {0, 5, 10, NAN, NAN, NAN, 30, 30};
    for (int j = 0; j < 8; ++j) {
        if (std::isnan(mouth[j])) {
            EXPECT_FALSE(u[0].appearance.row(j).allFinite()) << j;
            continue;
        }
        EXPECT_DOUBLE_EQ(u[0].appearance(j, 1), mouth[j]) << j;       // node 0 second: nodes {1, 0}
        EXPECT_DOUBLE_EQ(u[0].appearance(j, 0), -mouth[j] / 10) << j;  // node 1 first
    }
    EXPECT_DOUBLE_EQ(u[1].appearance(3, 1), 115.0);
    EXPECT_DOUBLE_EQ(u[1].appearance(4, 1), 120.0);  // past the last frame: held

    EXPECT_THROW(trainingUtterances(m, {0}, {"a", "z"}, features, speech), DataError);
    EXPECT_THROW(trainingUtterances(m, {0}, {"a"}, features, speech), InvalidArgument);
}

TEST(ClipTraining, ReadsEachClipsAudioAtTheModelsRateAndReportsProgress)
{
    const auto m = twoClipModel();
    const auto& speech = speechModel();
    FakeAudio audio;
    std::vector<std::string> reports;
    std::vector<Eigen::MatrixXf> features;
    const auto u = readTrainingUtterances(
        m, {0}, clips({"b", "a"}), speech, audio.callback(),
        [&](long done, long total, const std::string& id) {
            reports.push_back(std::to_string(done) + "/" + std::to_string(total) + " " + id);
        },
        &features);
    EXPECT_EQ(audio.read, (std::vector<std::string>{"b", "a"}));
    EXPECT_EQ(audio.rates, (std::vector<int>(2, speech.mfccOptions().sampleRate)));
    EXPECT_EQ(reports, (std::vector<std::string>{"0/2 ", "1/2 b", "2/2 a"}));
    ASSERT_EQ(features.size(), 2u);
    EXPECT_EQ(features[1], clipFeatures(clips({"a"})[0], speech, audio.callback()));
    EXPECT_EQ(u[0].frames(), 25);  // 0.5 s at 50 Hz
    EXPECT_EQ(u[0].appearance.rows(), 25);

    FakeAudio unused;
    EXPECT_THROW(readTrainingUtterances(m, {0}, clips({"a", "x"}), speech, unused.callback()), DataError);
    EXPECT_TRUE(unused.read.empty());  // refused before reading anything
}

TEST(ClipTraining, FitsAStandardisedSpeechPcaOnceAndThenKeepsIt)
{
    EXPECT_TRUE(speechModel().standardised());
    EXPECT_EQ(speechModel().cmnMode(), audio::CmnMode::Utterance);  // the defaults
    EXPECT_EQ(speechModel().cvnMode(), audio::CvnMode::Utterance);

    const std::string path = test::scratchDir("clip-training") + "/m.hface";
    io::ModelWriter::create(path).commit();
    FakeAudio audio;
    const SpeechNormalisation none{audio::CmnMode::None, audio::CvnMode::None};
    const SpeechModelChoice first = speechModelFor(path, clips({"a", "b"}), none, audio.callback());
    EXPECT_TRUE(first.fitted);
    EXPECT_EQ(first.speech.cmnMode(), audio::CmnMode::None);
    EXPECT_GE(first.speech.pca().keptEnergy(), 0.98);
    EXPECT_EQ(audio.read.size(), 2u);
    EXPECT_TRUE(io::ModelReader(path).has(audio::kSpeechGroup));

    // The file's /speech is kept, whatever normalisation is asked for now.
    const SpeechModelChoice second = speechModelFor(path, clips({"a", "b"}), SpeechNormalisation{}, audio.callback());
    EXPECT_FALSE(second.fitted);
    EXPECT_EQ(second.speech.cmnMode(), audio::CmnMode::None);
    EXPECT_EQ(audio.read.size(), 2u);  // no audio read
    EXPECT_EQ(speechFingerprint(second.speech), speechFingerprint(first.speech));
}
