// lib/speech2face: paired training data, speech context, trellis searches,
// HMCM, SAM, k-NN regression and the /synth group, on data drawn from a
// known source: a hidden "phone" sequence sets both the mouth (appearance)
// and the sound (speech), so a model that learns the pairing recovers the
// mouth from the sound.
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/speech2face/hmcm.hpp"
#include "hierface/speech2face/knn_regression.hpp"
#include "hierface/speech2face/mlp_regression.hpp"
#include "hierface/speech2face/sam.hpp"
#include "hierface/speech2face/synthesiser.hpp"
#include "hierface/speech2face/training_set.hpp"
#include "hierface/speech2face/trellis.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace hf;
using namespace hf::speech2face;

namespace {

// Sentences from a 4-phone source: phone p holds for 4..10 frames; the
// mouth c (d = 5) and the speech s (S = 3) are the phone's prototypes plus
// noise, c with a slow drift so frames are not identical.
std::vector<Utterance> phoneSentences(int sentences, std::uint64_t seed, std::vector<std::vector<int>>* phones = nullptr)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_int_distribution<int> dur(4, 10), next(0, 3);
    Eigen::MatrixXd mouth(4, 5), sound(4, 3);
    mouth << 0, 0, 0, 0, 0,  8, 2, 0, 1, 0,  -6, 5, 1, 0, 0,  3, -6, 2, 0, 1;
    sound << 0, 0, 0,  4, 0, 1,  0, 4, -1,  -3, -3, 2;
    std::vector<Utterance> out;
    for (int s = 0; s < sentences; ++s) {
        std::vector<int> seq;
        int p = 0;
        while (seq.size() < 80) {
            const int n = dur(rng);
            for (int k = 0; k < n; ++k) seq.push_back(p);
            p = next(rng);
        }
        Utterance u;
        u.id = "s" + std::to_string(s);
        u.speech.resize(static_cast<Eigen::Index>(seq.size()), 3);
        u.appearance.resize(static_cast<Eigen::Index>(seq.size()), 5);
        for (size_t t = 0; t < seq.size(); ++t) {
            for (int j = 0; j < 3; ++j) u.speech(static_cast<Eigen::Index>(t), j) = sound(seq[t], j) + 0.4 * noise(rng);
            for (int j = 0; j < 5; ++j) u.appearance(static_cast<Eigen::Index>(t), j) = mouth(seq[t], j) + 0.3 * noise(rng);
        }
        if (phones) phones->push_back(seq);
        out.push_back(std::move(u));
    }
    return out;
}

double correlation(const Eigen::VectorXd& a, const Eigen::VectorXd& b)
{
    const Eigen::ArrayXd x = a.array() - a.mean(), y = b.array() - b.mean();
    return (x * y).sum() / std::sqrt((x * x).sum() * (y * y).sum());
}

}  // namespace

TEST(TrainingSet, ResamplesVideoRateParametersAtSpeechFrameStarts)
{
    Eigen::MatrixXd c(4, 1);
    c << 0, 10, 20, 30;  // 25 Hz
    const Eigen::MatrixXd r = resampleToSpeechRate(c, 25.0, 9);
    // t_j = j/50 s = video frame j/2.
    const double want[] = {0, 5, 10, 15, 20, 25, 30, 30};
    for (int j = 0; j < 8; ++j) EXPECT_DOUBLE_EQ(r(j, 0), want[j]) << j;
    EXPECT_TRUE(std::isnan(r(8, 0)));  // more than one video frame past the end
    c(1, 0) = std::nan("");
    const Eigen::MatrixXd g = resampleToSpeechRate(c, 25.0, 6);
    EXPECT_DOUBLE_EQ(g(0, 0), 0.0);
    EXPECT_TRUE(std::isnan(g(1, 0)) && std::isnan(g(2, 0)) && std::isnan(g(3, 0)));
    EXPECT_DOUBLE_EQ(g(4, 0), 20.0);
    EXPECT_THROW(resampleToSpeechRate(c, 0.0, 3), InvalidArgument);
}

TEST(TrainingSet, StacksOnlyFramesWithSpeechAndFace)
{
    auto u = phoneSentences(2, 3);
    u[0].appearance(5, 2) = std::nan("");
    u[1].speech(7, 0) = std::nan("");
    Eigen::MatrixXd s, a;
    std::vector<FrameIndex> where;
    stackValidFrames(u, &s, &a, &where);
    EXPECT_EQ(s.rows(), u[0].frames() + u[1].frames() - 2);
    EXPECT_EQ(where[5].utterance, 0);
    EXPECT_EQ(where[5].frame, 6);
    EXPECT_TRUE(s.allFinite() && a.allFinite());
}

TEST(SpeechContext, StacksNeighboursWithRepeatedEdges)
{
    Eigen::MatrixXd x(4, 2);
    x << 1, 10, 2, 20, 3, 30, 4, 40;
    const Eigen::MatrixXd y = withContext(x, SpeechContext{1, 2});
    ASSERT_EQ(y.cols(), 6);
    // Row 1: neighbours t-2 (clamped to 0), t, t+2.
    EXPECT_EQ(y.row(1), (Eigen::RowVectorXd(6) << 1, 10, 2, 20, 4, 40).finished());
    EXPECT_EQ(withContext(x, SpeechContext{}), x);
    EXPECT_THROW(withContext(x, SpeechContext{-1, 1}), InvalidArgument);
}

TEST(Trellis, ViterbiFindsTheCheapestPathAndFavoursContinuations)
{
    // 4 candidates with 1-D join vectors; 3 columns.
    CandidateJoins joins;
    joins.join = (Eigen::MatrixXd(4, 1) << 0.0, 1.0, 5.0, 5.2).finished();
    joins.next = {-1, -1, 3, -1};  // candidate 2 is followed by 3 in its sentence
    std::vector<TrellisColumn> cols(3);
    cols[0] = {{0, 2}, (Eigen::VectorXd(2) << 0.0, 0.5).finished()};
    cols[1] = {{1, 3}, (Eigen::VectorXd(2) << 0.0, 0.6).finished()};
    cols[2] = {{0, 2}, (Eigen::VectorXd(2) << 0.0, 0.5).finished()};
    // Brute force over all 8 paths.
    auto cost = [&](const std::vector<int>& path, double w) {
        double c = 0;
        for (size_t t = 0; t < 3; ++t) {
            const auto& col = cols[t];
            const size_t k = static_cast<size_t>(std::find(col.ids.begin(), col.ids.end(), path[t]) - col.ids.begin());
            c += col.target(static_cast<Eigen::Index>(k));
            if (t > 0 && joins.next[static_cast<size_t>(path[t - 1])] != path[t]) {
                const double d = joins.join(path[t - 1], 0) - joins.join(path[t], 0);
                c += w * d * d;
            }
        }
        return c;
    };
    for (double w : {0.0, 0.1, 1.0, 10.0}) {
        double best = 1e300;
        for (int a : cols[0].ids)
            for (int b : cols[1].ids)
                for (int c : cols[2].ids) best = std::min(best, cost({a, b, c}, w));
        const auto path = viterbiSearch(cols, joins, ViterbiOptions{w, 100});
        EXPECT_NEAR(cost(path, w), best, 1e-12) << "join weight " << w;
    }
    // A heavy join weight makes the free continuation 2 -> 3 win over the
    // cheaper targets 0 -> 1.
    const auto heavy = viterbiSearch(cols, joins, ViterbiOptions{10.0, 100});
    EXPECT_EQ(heavy[0], 2);
    EXPECT_EQ(heavy[1], 3);
    EXPECT_THROW(viterbiSearch({{{}, Eigen::VectorXd()}}, joins, {}), InvalidArgument);
}

TEST(Trellis, ThesisSearchMultipliesJoinSumAndSpeechDistance)
{
    // Candidates on a line; identity precision.
    const Eigen::MatrixXd app = (Eigen::MatrixXd(4, 1) << 0.0, 1.0, 3.0, 10.0).finished();
    const Eigen::MatrixXd id = Eigen::MatrixXd::Identity(1, 1);
    std::vector<TrellisColumn> cols(2);
    cols[0] = {{0, 1}, (Eigen::VectorXd(2) << 2.0, 1.0).finished()};  // eq 8.1: least speech distance = candidate 1
    cols[1] = {{2, 3}, (Eigen::VectorXd(2) << 1.0, 0.1).finished()};
    // Column 2: candidate 2: ((3-0)² + (3-1)²) · 1.0 = 13; candidate 3: ((10)² + 9²) · 0.1 = 18.1.
    const auto path = thesisSearch(cols, app, {&id, &id});
    EXPECT_EQ(path[0], 1);
    EXPECT_EQ(path[1], 2);
}

TEST(Hmcm, LearnsTheSpeechToMouthPairingAndRoundTrips)
{
    std::vector<std::vector<int>> phones;
    const auto train = phoneSentences(30, 11, &phones);
    HmcmOptions o;
    o.states = 4;
    o.energy = 0.95;
    o.restarts = 2;
    o.iterations = 20;
    const HmcmModel m = HmcmModel::train(train, o);
    EXPECT_EQ(m.states(), 4);
    EXPECT_EQ(m.appearanceDims(), 5);

    const auto test = phoneSentences(3, 99);
    for (auto search : {TrellisSearch::Thesis, TrellisSearch::Viterbi}) {
        HmcmSearchOptions so;
        so.search = search;
        double r = 0;
        for (const auto& u : test) r += correlation(m.synthesise(u.speech, so).col(0), u.appearance.col(0));
        EXPECT_GT(r / 3, 0.9) << searchName(search);
    }

    const std::string path = test::scratchDir("speech2face") + "/hmcm.hface";
    {
        auto w = io::ModelWriter::create(path);
        m.save(w, "/synth/hmcm");
        w.commit();
    }
    const HmcmModel back = HmcmModel::load(io::ModelReader(path), "/synth/hmcm");
    HmcmSearchOptions so;
    EXPECT_EQ(back.synthesise(test[0].speech, so), m.synthesise(test[0].speech, so));
}

TEST(Sam, LearnsThePairingAndMedianFilters)
{
    const auto train = phoneSentences(30, 5);
    SamOptions o;
    o.clusters = 4;
    o.energy = 0.95;
    o.restarts = 2;
    const SamModel m = SamModel::train(train, o);
    const auto test = phoneSentences(3, 77);
    double r = 0;
    for (const auto& u : test) r += correlation(m.synthesise(u.speech).col(0), u.appearance.col(0));
    EXPECT_GT(r / 3, 0.85);

    const Eigen::MatrixXd x = (Eigen::MatrixXd(5, 1) << 1, 9, 2, 3, 100).finished();
    const Eigen::MatrixXd y = medianFilter(x, 3);
    EXPECT_EQ(y(1, 0), 2);  // the spike at frame 1 is removed
    EXPECT_EQ(y(3, 0), 3);
    EXPECT_THROW(medianFilter(x, 2), InvalidArgument);

    const std::string path = test::scratchDir("speech2face") + "/sam.hface";
    {
        auto w = io::ModelWriter::create(path);
        m.save(w, "/synth/sam");
        w.commit();
    }
    EXPECT_EQ(SamModel::load(io::ModelReader(path), "/synth/sam").synthesise(test[1].speech), m.synthesise(test[1].speech));
}

TEST(KnnRegression, OneNeighbourReturnsTheTrainingFrame)
{
    const auto train = phoneSentences(4, 8);
    const KnnRegression knn(train, 1);
    EXPECT_TRUE(knn.predict(train[2].speech).isApprox(train[2].appearance, 1e-12));
    EXPECT_THROW(KnnRegression(train, 0), InvalidArgument);
}

// The mouth leads the sound by 3 frames (c_t follows the phone of t+3), as
// lips shape a sound before it is heard: only a model that sees ahead can
// recover it.
TEST(MlpRegression, LearnsAMouthThatLeadsTheSoundAndRoundTrips)
{
    std::vector<Utterance> train = phoneSentences(60, 21), test = phoneSentences(4, 22);
    auto lead = [](std::vector<Utterance>& us) {
        for (auto& u : us) {
            const Eigen::Index T = u.speech.rows();
            Eigen::MatrixXd c = u.appearance;
            for (Eigen::Index t = 0; t < T; ++t) c.row(t) = u.appearance.row(std::min<Eigen::Index>(T - 1, t + 3));
            u.appearance = c;
        }
    };
    lead(train);
    lead(test);
    MlpRegressionOptions o;
    o.net.hidden = {32, 32};
    o.net.maxEpochs = 40;
    o.net.batch = 64;
    o.net.learningRate = 3e-3;
    auto meanR = [&](const MlpRegression& m) {
        double r = 0;
        for (const auto& u : test) r += correlation(m.predict(withContext(u.speech, m.context())).col(0), u.appearance.col(0));
        return r / double(test.size());
    };
    o.context = {5, 1};
    o.ensemble = 2;
    const MlpRegression ahead = MlpRegression::train(train, o);
    EXPECT_EQ(ahead.networks(), 2);
    o.context = {0, 1};
    const MlpRegression blind = MlpRegression::train(train, o);
    EXPECT_GT(meanR(ahead), 0.9);
    EXPECT_LT(meanR(blind), 0.75);  // a frame alone cannot know the next phone
    EXPECT_GT(ahead.bestEpoch(), 0);
    EXPECT_TRUE(std::isfinite(ahead.validationLoss()));  // 60 sentences: every 10th held out

    const std::string path = test::scratchDir("speech2face") + "/mlp.hface";
    {
        auto w = io::ModelWriter::create(path);
        ahead.save(w, "/synth/mlp");
        w.commit();
    }
    const MlpRegression back = MlpRegression::load(io::ModelReader(path), "/synth/mlp");
    EXPECT_EQ(back.context().frames, 5);
    const Eigen::MatrixXd x = withContext(test[0].speech, back.context());
    EXPECT_EQ(back.predict(x), ahead.predict(x));
    EXPECT_THROW(back.predict(test[0].speech), InvalidArgument);  // no context: wrong width
    {
        auto w = io::ModelWriter::update(path);
        w.resetGroup("/synth/mlp/net_1/layer_1");  // a layer that no longer fits the one before
        w.writeMatrix("/synth/mlp/net_1/layer_1/weights", Eigen::MatrixXd::Ones(32, 7), true);
        w.writeVector("/synth/mlp/net_1/layer_1/bias", Eigen::VectorXd::Zero(32), true);
        w.commit();
    }
    EXPECT_THROW(MlpRegression::load(io::ModelReader(path), "/synth/mlp"), FormatError);
}

TEST(Synthesiser, CutsLongInputAtTheQuietestFrames)
{
    Eigen::VectorXd e = Eigen::VectorXd::Ones(100);
    e(40) = -5.0;  // inside 38..49, the last quarter of the first 50 frames
    e(20) = -9.0;  // quieter, but too early to be a cut
    e(85) = -3.0;  // inside 78..89, the last quarter of the second span
    const auto seg = segmentAtSilences(e, 50);
    ASSERT_EQ(seg.size(), 3u);
    EXPECT_EQ(seg[0].begin, 0);
    EXPECT_EQ(seg[0].end, 40);
    EXPECT_EQ(seg[1].begin, 40);
    EXPECT_EQ(seg[1].end, 85);
    for (const auto& s : seg) EXPECT_LE(s.end - s.begin, 50);
    EXPECT_EQ(seg.back().end, 100);
}
