// Tests for lib/eval's evaluation of speech-driven synthesis: trajectory
// scores against truth frames made from the node itself (so a perfect
// synthesis scores exactly 0 and a shifted one has a known lag), sampling at
// video frames, the mouth opening of a node's shape, the loudness and k-NN
// baselines, the list of configurations (through a fake synthesiser), the
// protocol, cross-validation folds and pooling, and the resynthesis line.
#include "hierface/core/error.hpp"
#include "hierface/eval/articulation.hpp"
#include "hierface/eval/cross_validation.hpp"
#include "hierface/eval/judge.hpp"
#include "hierface/eval/loudness_baseline.hpp"
#include "hierface/eval/resynth_figures.hpp"
#include "hierface/eval/synthesis_configs.hpp"
#include "hierface/eval/synthesis_eval.hpp"
#include "hierface/eval/trajectory.hpp"

#include "synthetic_frames.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <limits>
#include <map>
#include <vector>

namespace hf::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- sampling, opening, loudness: no model needed ----

TEST(SampleAtVideoFrames, InterpolatesLinearlyAndHoldsTheEnd)
{
    Eigen::MatrixXd x(6, 2);
    for (int t = 0; t < 6; ++t) x.row(t) << 10.0 * t, -t;
    // 50 Hz at 25 fps: every second row.
    const Eigen::MatrixXd half = sampleAtVideoFrames(x, 50.0, 25.0, 4);
    ASSERT_EQ(half.rows(), 4);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(half.row(k), x.row(2 * k)) << k;
    EXPECT_EQ(half.row(3), x.row(5)) << "past the end: held at the last row";
    // 50 Hz at 20 fps: frame 1 lies half way between rows 2 and 3.
    const Eigen::MatrixXd between = sampleAtVideoFrames(x, 50.0, 20.0, 2);
    EXPECT_DOUBLE_EQ(between(1, 0), 25.0);
    EXPECT_DOUBLE_EQ(between(1, 1), -2.5);

    const Eigen::MatrixXd none = sampleAtVideoFrames(Eigen::MatrixXd(0, 2), 50.0, 25.0, 3);
    ASSERT_EQ(none.rows(), 3);
    EXPECT_TRUE(none.array().isNaN().all());
    EXPECT_THROW(sampleAtVideoFrames(x, 0.0, 25.0, 3), InvalidArgument);
    EXPECT_THROW(sampleAtVideoFrames(x, 50.0, -1.0, 3), InvalidArgument);
    EXPECT_THROW(sampleAtVideoFrames(x, 50.0, 25.0, -1), InvalidArgument);
}

TEST(NodeMouthOpening, InnerLipGapOfTheNodesPoints)
{
    model::NodeModel node;
    for (int p = 48; p < 68; ++p) node.points.push_back(p);
    shape::Shape2d s = shape::Shape2d::Zero(20, 2);
    const auto at = [](int landmark) { return landmark - 48; };
    // Gaps 2, 4 and 6 px between the upper (61–63) and lower (67–65) inner lip.
    s.row(at(61)) << 0, 0;
    s.row(at(67)) << 0, 2;
    s.row(at(62)) << 1, 0;
    s.row(at(66)) << 1, 4;
    s.row(at(63)) << 2, 0;
    s.row(at(65)) << 2, 6;
    EXPECT_DOUBLE_EQ(nodeMouthOpening(node, s), 4.0);

    model::NodeModel outer;  // outer lip only: no inner gap to measure
    for (int p = 48; p < 60; ++p) outer.points.push_back(p);
    EXPECT_TRUE(std::isnan(nodeMouthOpening(outer, s.topRows(12))));
}

TEST(LoudnessBaseline, SmoothsEnergyOverFiveFrames)
{
    Eigen::VectorXd x(5);
    x << 0, 0, 5, 0, 0;
    Eigen::VectorXd expect(5);
    expect << 0, 5.0 / 3, 5.0 / 3, 5.0 / 3, 0;
    EXPECT_TRUE(smooth(x, 1).isApprox(expect));
    Eigen::VectorXd two(2);
    two << 3, 6;
    EXPECT_EQ(smooth(two, 2), Eigen::VectorXd::Constant(2, 4.5)) << "edges average the frames available";
}

TEST(LoudnessBaseline, RecoversAnExactLineAndSkipsNaN)
{
    std::vector<Eigen::VectorXd> energy, value;
    for (int u = 0; u < 2; ++u) {
        Eigen::VectorXd e(8);
        for (int t = 0; t < 8; ++t) e(t) = std::sin(0.7 * t + u) * 3.0 + t;
        Eigen::VectorXd v = (2.0 * smooth(e, 2).array() + 1.0).matrix();
        v(3) = kNaN;  // not a training frame
        energy.push_back(e);
        value.push_back(v);
    }
    const LoudnessBaseline b(energy, value, 1, 3);
    EXPECT_NEAR(b.slope(), 2.0, 1e-12);
    const Eigen::MatrixXd p = b.predict(energy[0]);
    ASSERT_EQ(p.rows(), 8);
    ASSERT_EQ(p.cols(), 3);
    EXPECT_TRUE(p.col(1).isApprox((2.0 * smooth(energy[0], 2).array() + 1.0).matrix(), 1e-12));
    EXPECT_EQ(p.col(0), Eigen::VectorXd::Zero(8)) << "the other modes stay at the mean";
    EXPECT_EQ(p.col(2), Eigen::VectorXd::Zero(8));

    // Constant energy: no slope, the mean value everywhere.
    const LoudnessBaseline flat({Eigen::VectorXd::Constant(4, 2.0)}, {Eigen::VectorXd::LinSpaced(4, 1.0, 4.0)}, 0, 1);
    EXPECT_EQ(flat.slope(), 0.0);
    EXPECT_DOUBLE_EQ(flat.predict(Eigen::VectorXd::Zero(1))(0, 0), 2.5);

    EXPECT_THROW(LoudnessBaseline({Eigen::VectorXd::Ones(3)}, {Eigen::VectorXd::Constant(3, kNaN)}, 0, 1), DataError);
    EXPECT_THROW(LoudnessBaseline(energy, value, 3, 3), InvalidArgument) << "mode outside c";
    EXPECT_THROW(LoudnessBaseline(energy, {value[0]}, 0, 3), InvalidArgument);
}

// ---- the baselines and the list of configurations ----

// Two training utterances whose c follows the energy exactly in mode 1, so
// both baselines have a known answer.
struct Training {
    std::vector<speech2face::Utterance> utterances;
    std::vector<Eigen::MatrixXf> features;
};

Training training()
{
    Training t;
    for (int u = 0; u < 2; ++u) {
        const int T = 30;
        speech2face::Utterance utt;
        utt.id = "u" + std::to_string(u);
        utt.speech.resize(T, 2);
        Eigen::MatrixXf f(T, 3);
        for (int k = 0; k < T; ++k) {
            const double e = std::sin(0.3 * k + 2 * u) * 4.0;
            f.row(k) << static_cast<float>(e), static_cast<float>(k), 0.0f;
            utt.speech.row(k) << std::cos(0.21 * k + u) + 3 * u, std::sin(0.13 * k * (u + 1));
        }
        utt.appearance.resize(T, 3);  // d = 2 learnt, a third column (another node) ignored
        const Eigen::VectorXd s = smooth(f.col(0).cast<double>(), 2);
        for (int k = 0; k < T; ++k) utt.appearance.row(k) << 0.1 * k - u, 3.0 * s(k) - 1.0, 99.0;
        t.utterances.push_back(utt);
        t.features.push_back(f);
    }
    return t;
}

TEST(SpeechBaselines, KnnOfATrainingFrameIsItselfAndLoudnessIsTheLine)
{
    const Training t = training();
    const SpeechBaselines b(t.utterances, t.features, 2, 1, 1);
    const Eigen::MatrixXd knn = b.knn(t.utterances[1].speech);
    ASSERT_EQ(knn.cols(), 2);
    EXPECT_TRUE(knn.isApprox(t.utterances[1].appearance.leftCols(2))) << "k = 1 finds each training frame itself";
    const Eigen::MatrixXd loud = b.loudness(t.features[0]);
    ASSERT_EQ(loud.cols(), 2);
    EXPECT_TRUE(loud.col(1).isApprox(t.utterances[0].appearance.col(1), 1e-9));
    EXPECT_NEAR(b.loudnessModel().slope(), 3.0, 1e-9);
    EXPECT_THROW(SpeechBaselines(t.utterances, {t.features[0]}, 2, 1, 1), InvalidArgument);
}

TEST(SpeechBaselines, OpeningModeIsTheMeasuredOne)
{
    model::NodeModel node;
    EXPECT_EQ(openingMode(node), 0);
    model::ModeMeaning m;
    m.feature = model::Feature::MouthOpen;
    m.mode = 2;
    node.meanings.push_back(m);
    EXPECT_EQ(openingMode(node), 2);
}

// A synthesiser that records the options of each configuration and returns
// a 50 Hz trajectory of value (index of the configuration + 1) with one
// column more than d, so the cut to d and the sampling show.
class FakeMethods : public SynthesisMethods {
public:
    bool sam = false;
    std::optional<int> mlp;
    speech2face::SynthesisOptions def{speech2face::Method::Nn, {}, false, 7};
    mutable std::vector<speech2face::SynthesisOptions> made;

    speech2face::SynthesisOptions defaults() const override { return def; }
    bool hasSam() const override { return sam; }
    std::optional<int> mlpContextFrames() const override { return mlp; }
    SynthesisRun make(const speech2face::SynthesisOptions& o) const override
    {
        made.push_back(o);
        const double value = static_cast<double>(made.size());
        return [value](const Eigen::MatrixXf& features) {
            return Eigen::MatrixXd::Constant(features.rows(), 3, value).eval();
        };
    }
};

std::vector<std::string> namesOf(const std::vector<Configuration>& c)
{
    std::vector<std::string> out;
    for (const auto& x : c) out.push_back(x.name);
    return out;
}

EvalSentence plainSentence(const std::string& id, int frames, double truthValue)
{
    EvalSentence s;
    s.id = id;
    s.features = Eigen::MatrixXf::Zero(2 * frames, 3);
    s.speech = Eigen::MatrixXd::Zero(2 * frames, 2);
    s.truth.resize(static_cast<size_t>(frames));
    s.truthC = Eigen::MatrixXd::Constant(frames, 2, truthValue);
    return s;
}

TEST(StandardConfigurations, ListsTheMethodsAndBaselinesWithTheirOptions)
{
    const Training t = training();
    const SpeechBaselines baselines(t.utterances, t.features, 2, 1, 1);
    FakeMethods methods;
    const std::vector<EvalSentence> one = {plainSentence("a", 4, 1.0)};
    EXPECT_EQ(namesOf(standardConfigurations(methods, baselines, one, 2, 50.0, 25.0)),
              (std::vector<std::string>{"default", "hmcm-thesis", "hmcm-viterbi", "nn", "mean", "loudness", "knn"}))
        << "no MLP, no SAM, one sentence: no other-sentence";

    methods.made.clear();
    methods.sam = true;
    methods.mlp = 15;
    methods.def.hmcm.viterbi.beam = 3;
    const std::vector<EvalSentence> two = {plainSentence("a", 4, 1.0), plainSentence("b", 3, 5.0)};
    const auto configs = standardConfigurations(methods, baselines, two, 2, 50.0, 25.0);
    ASSERT_EQ(namesOf(configs), (std::vector<std::string>{"default", "hmcm-thesis", "hmcm-viterbi", "nn", "mlp", "mlp-raw",
                                                          "sam", "mean", "other-sentence", "loudness", "knn"}));
    EXPECT_EQ(configs[0].description, "default: nn");
    EXPECT_NE(configs[4].description.find("+-300 ms"), std::string::npos) << configs[4].description;

    using speech2face::Method;
    using speech2face::TrellisSearch;
    ASSERT_EQ(methods.made.size(), 7u);
    EXPECT_EQ(methods.made[0].method, Method::Nn);
    EXPECT_EQ(methods.made[0].neighbours, 7);
    EXPECT_EQ(methods.made[1].method, Method::Hmcm);
    EXPECT_EQ(methods.made[1].hmcm.search, TrellisSearch::Thesis);
    EXPECT_TRUE(methods.made[1].postFilter);
    EXPECT_EQ(methods.made[2].hmcm.search, TrellisSearch::Viterbi);
    EXPECT_EQ(methods.made[2].hmcm.viterbi.beam, 3) << "Viterbi with the default's settings";
    EXPECT_EQ(methods.made[3].method, Method::Nn);
    EXPECT_EQ(methods.made[3].neighbours, 7);
    EXPECT_TRUE(methods.made[4].postFilter);
    EXPECT_EQ(methods.made[4].method, Method::Mlp);
    EXPECT_FALSE(methods.made[5].postFilter);
    EXPECT_EQ(methods.made[6].method, Method::Sam);
    EXPECT_FALSE(methods.made[6].postFilter);

    // Synthesised trajectories: cut to d, one row per video frame.
    const Eigen::MatrixXd nn = configs[3].run(two, 1);
    EXPECT_EQ(nn, Eigen::MatrixXd::Constant(3, 2, 4.0));
    EXPECT_EQ(configs[7].run(two, 0), Eigen::MatrixXd::Zero(4, 2)) << "mean mouth";
    EXPECT_EQ(configs[8].run(two, 0), Eigen::MatrixXd::Constant(4, 2, 5.0)) << "the next sentence's truth, held";
    EXPECT_EQ(configs[8].run(two, 1), Eigen::MatrixXd::Constant(3, 2, 1.0)) << "the last sentence takes the first";
    EXPECT_EQ(configs[9].run(two, 0).rows(), 4);
    EXPECT_EQ(configs[10].run(two, 0).cols(), 2);
}

// ---- folds and pooling ----

TEST(SentenceFolds, EveryPositionIsTestedOnce)
{
    const auto folds = sentenceFolds(7, 3);
    ASSERT_EQ(folds.size(), 3u);
    EXPECT_EQ(folds[0].test, (std::vector<size_t>{0, 3, 6}));
    EXPECT_EQ(folds[1].test, (std::vector<size_t>{1, 4}));
    EXPECT_EQ(folds[2].test, (std::vector<size_t>{2, 5}));
    EXPECT_EQ(folds[1].train, (std::vector<size_t>{0, 2, 3, 5, 6}));
    EXPECT_THROW(sentenceFolds(7, 1), InvalidArgument);
    EXPECT_THROW(sentenceFolds(5, 3), DataError) << "two sentences per fold";
    EXPECT_NO_THROW(sentenceFolds(6, 3));
}

ConfigResult configWith(const std::string& name, std::vector<double> r0, std::vector<int> frames)
{
    ConfigResult c{name, name + " described", {}, {}, {}};
    for (double r : r0) {
        TrajectoryScores s;
        s.openingR0 = r;
        c.scores.push_back(s);
        c.trajectories.push_back(Eigen::MatrixXd::Constant(1, 1, r));
    }
    std::vector<double> opening(frames.size(), 1.0);
    c.silence.add(opening, opening, frames, std::vector<bool>(10, true));
    return c;
}

TEST(CrossValidate, PoolsTheFoldsInOrderMatchingConfigurationsByName)
{
    const auto folds = sentenceFolds(4, 2);
    std::vector<int> called;
    const EvalResult pooled = crossValidate(folds, [&](int f, const Fold& fold) {
        called.push_back(f);
        EvalResult r;
        for (size_t i : fold.test) r.ids.push_back("s" + std::to_string(i));
        r.truths.resize(fold.test.size());
        r.configs.push_back(configWith("a", {0.1 + f, 0.2 + f}, {0, 1}));
        r.configs.push_back(configWith(f == 0 ? "b" : "c", {0.5, 0.6}, {2}));
        return r;
    });
    EXPECT_EQ(called, (std::vector<int>{0, 1}));
    EXPECT_EQ(pooled.ids, (std::vector<std::string>{"s0", "s2", "s1", "s3"}));
    EXPECT_EQ(pooled.truths.size(), 4u);
    ASSERT_EQ(pooled.configs.size(), 3u);
    const ConfigResult* a = pooled.find("a");
    ASSERT_NE(a, nullptr);
    ASSERT_EQ(a->scores.size(), 4u);
    EXPECT_EQ(a->scores[2].openingR0, 1.1);
    EXPECT_EQ(a->trajectories.size(), 4u);
    EXPECT_EQ(a->silence.result().frames, 4) << "silence frames of both folds";
    EXPECT_EQ(pooled.configs[2].name, "c") << "a configuration only one fold has is appended";
    EXPECT_EQ(pooled.configs[2].description, "c described");
    EXPECT_EQ(pooled.find("d"), nullptr);
}

// ---- scoring against truth frames made from a real node ----

// The mouth node of the synthetic model 1 and truth frames it would give for
// a known c trajectory: pose identity, α = 1, β = 0, luminance and the
// node's landmarks synthesised from c itself (the others a real face's). So a synthesis equal to c scores exactly 0.
struct NodeTruth {
    std::shared_ptr<const model::SpeakerModel> model = test::syntheticModel1();
    const model::NodeModel& node = model->node("mouth");
    int d = node.appearance.modes();

    TruthFrame frame(const Eigen::VectorXd& c) const
    {
        TruthFrame f;
        f.valid = true;
        f.analysis.c = c;
        const model::NodeSynthesis syn = node.synthesise(c);
        f.analysis.y = node.denormalise(syn.grey, 1.0, 0.0);
        f.landmarks = test::syntheticCorpus().clips[0].frames[0].landmarks;  // a whole face for the virtual forehead
        for (size_t k = 0; k < node.points.size(); ++k)
            f.landmarks.row(node.points[k]) = syn.shape.row(static_cast<Eigen::Index>(k));
        return f;
    }
    // Mode `openMode` swings the mouth open and shut over `frames` frames.
    Eigen::MatrixXd trajectory(int frames) const
    {
        Eigen::MatrixXd c = Eigen::MatrixXd::Zero(frames, d);
        const Eigen::VectorXd sd = node.appearance.standardDeviations();
        for (int k = 0; k < frames; ++k) {
            c(k, openingMode(node)) = 1.5 * sd(openingMode(node)) * std::sin(0.45 * k);
            if (d > 1) c(k, (openingMode(node) + 1) % d) = 0.3 * sd((openingMode(node) + 1) % d) * std::cos(0.2 * k);
        }
        return c;
    }
    std::vector<TruthFrame> truth(const Eigen::MatrixXd& c) const
    {
        std::vector<TruthFrame> out;
        for (Eigen::Index k = 0; k < c.rows(); ++k) out.push_back(frame(c.row(k).transpose()));
        return out;
    }
};

const NodeTruth& nodeTruth()
{
    static const NodeTruth t;
    return t;
}

TEST(ScoreTrajectory, TheTruthItselfScoresZero)
{
    const NodeTruth& n = nodeTruth();
    const Eigen::MatrixXd c = n.trajectory(30);
    const TrajectoryScores s = scoreTrajectory(n.node, n.truth(c), c);
    EXPECT_EQ(s.frames, 30);
    EXPECT_NEAR(s.luminanceRms, 0.0, 1e-3);  // float luminance
    EXPECT_NEAR(s.shapeRmsPx, 0.0, 1e-9);
    EXPECT_EQ(s.cRms, 0.0);
    EXPECT_NEAR(s.bxRms, 0.0, 1e-12);
    EXPECT_NEAR(s.blRms, 0.0, 1e-12);
    EXPECT_NEAR(s.openingR0, 1.0, 1e-12);
    EXPECT_EQ(s.openingLag, 0);
    EXPECT_EQ(s.openingFrames.size(), 30u);
}

TEST(ScoreTrajectory, AnOffsetInCIsItsRms)
{
    const NodeTruth& n = nodeTruth();
    const Eigen::MatrixXd c = n.trajectory(20);
    const TrajectoryScores s = scoreTrajectory(n.node, n.truth(c), (c.array() + 0.5).matrix());
    EXPECT_NEAR(s.cRms, 0.5, 1e-12);
    EXPECT_GT(s.luminanceRms, 1e-3);  // α = 1: the normalised scale
    EXPECT_GT(s.shapeRmsPx, 0.0);
}

TEST(ScoreTrajectory, TwoFramesLateGivesLagTwoAndTheShiftedCorrelation)
{
    const NodeTruth& n = nodeTruth();
    const int T = 40;
    const Eigen::MatrixXd c = n.trajectory(T);
    Eigen::MatrixXd late(T, n.d);
    for (int k = 0; k < T; ++k) late.row(k) = c.row(std::max(0, k - 2));
    const std::vector<TruthFrame> truth = n.truth(c);
    const TrajectoryScores s = scoreTrajectory(n.node, truth, late);
    EXPECT_EQ(s.openingLag, 2) << "positive = synthesis late";
    EXPECT_NEAR(s.openingRLag, 1.0, 1e-12);
    // r0: the truth's opening against itself two frames later.
    std::vector<double> real, shifted;
    for (int k = 0; k < T; ++k) {
        real.push_back(mouthOpening(truth[static_cast<size_t>(k)].landmarks));
        shifted.push_back(mouthOpening(truth[static_cast<size_t>(std::max(0, k - 2))].landmarks));
    }
    const double expected = pearson(real, shifted);
    EXPECT_LT(expected, 0.9) << "the example must tell lag 0 from lag 2";
    EXPECT_NEAR(s.openingR0, expected, 1e-12);
}

TEST(ScoreTrajectory, SkipsFramesWithoutAFaceOrAValueAndRefusesTooFew)
{
    const NodeTruth& n = nodeTruth();
    Eigen::MatrixXd c = n.trajectory(10);
    std::vector<TruthFrame> truth = n.truth(c);
    truth[2].valid = false;
    Eigen::MatrixXd synth = c;
    synth.row(5).setConstant(kNaN);
    const TrajectoryScores s = scoreTrajectory(n.node, truth, synth);
    EXPECT_EQ(s.frames, 8);
    EXPECT_EQ(s.openingFrames, (std::vector<int>{0, 1, 3, 4, 6, 7, 8, 9}));
    EXPECT_EQ(s.cRms, 0.0);

    for (size_t k = 0; k < 8; ++k) truth[k].valid = false;
    EXPECT_THROW(scoreTrajectory(n.node, truth, synth), DataError) << "2 frames left";
    EXPECT_THROW(scoreTrajectory(n.node, n.truth(c), c.leftCols(n.d - 1)), InvalidArgument);
    EXPECT_THROW(scoreTrajectory(n.node, n.truth(c), c.topRows(9)), InvalidArgument);
}

TEST(TruthParameters, RowsOfValidFramesNaNElsewhere)
{
    const NodeTruth& n = nodeTruth();
    const Eigen::MatrixXd c = n.trajectory(5);
    std::vector<TruthFrame> truth = n.truth(c);
    truth[1].valid = false;
    const Eigen::MatrixXd t = truthParameters(truth, n.d);
    EXPECT_EQ(t.row(0), c.row(0));
    EXPECT_TRUE(t.row(1).array().isNaN().all());
    EXPECT_EQ(t.row(4), c.row(4));
    EXPECT_THROW(truthParameters(truth, n.d + 1), InvalidArgument);
}

TEST(Evaluate, ScoresEveryConfigurationOnEverySentenceAndPoolsSilence)
{
    const NodeTruth& n = nodeTruth();
    std::vector<EvalSentence> sentences;
    for (int i = 0; i < 2; ++i) {
        EvalSentence s;
        s.id = "s" + std::to_string(i);
        const Eigen::MatrixXd c = n.trajectory(12 + 4 * i);
        s.truth = n.truth(c);
        s.truthC = truthParameters(s.truth, n.d);
        s.stillFrames.assign(s.truth.size(), false);
        for (size_t k = 0; k < 5; ++k) s.stillFrames[k] = true;
        sentences.push_back(s);
    }
    const std::vector<Configuration> configs = {
        {"truth", "the real trajectory", [](const std::vector<EvalSentence>& all, size_t i) { return all[i].truthC; }},
        {"late", "two frames late",
         [](const std::vector<EvalSentence>& all, size_t i) {
             Eigen::MatrixXd c = all[i].truthC;
             for (Eigen::Index k = c.rows() - 1; k >= 2; --k) c.row(k) = all[i].truthC.row(k - 2);
             return c;
         }},
    };
    std::vector<std::string> done;
    const EvalResult r = evaluate(n.node, configs, sentences, [&](const ConfigResult& c) { done.push_back(c.name); });
    EXPECT_EQ(done, (std::vector<std::string>{"truth", "late"}));
    EXPECT_EQ(r.ids, (std::vector<std::string>{"s0", "s1"}));
    ASSERT_EQ(r.truths.size(), 2u);
    EXPECT_EQ(r.truths[1].rows(), 16);
    ASSERT_EQ(r.configs.size(), 2u);
    const ConfigResult& truth = r.configs[0];
    ASSERT_EQ(truth.scores.size(), 2u);
    EXPECT_EQ(truth.scores[1].frames, 16);
    EXPECT_EQ(truth.scores[0].cRms, 0.0);
    EXPECT_EQ(truth.trajectories[1], sentences[1].truthC);
    EXPECT_EQ(r.configs[1].scores[0].openingLag, 2);
    const SilenceScores silence = truth.silence.result();
    EXPECT_EQ(silence.frames, 10) << "5 still frames per sentence";
    EXPECT_NEAR(silence.sdRatio(), 1.0, 1e-12);
    EXPECT_NEAR(silence.meanOffset(), 0.0, 1e-12);
}

// With a word alignment every configuration counts the bilabial closures
// and wide openings of each sentence (articulation.hpp) and sums them; a
// sentence without words adds nothing, and pooling folds adds the counts.
TEST(Evaluate, CountsClosuresAndOpeningsOfSentencesWithWords)
{
    const NodeTruth& n = nodeTruth();
    std::vector<EvalSentence> sentences;
    for (int i = 0; i < 3; ++i) {
        EvalSentence s;
        s.id = "w" + std::to_string(i);
        s.truth = n.truth(n.trajectory(30));
        s.truthC = truthParameters(s.truth, n.d);
        s.fps = 25.0;
        if (i < 2)  // the third sentence has no alignment
            for (int w = 0; w < 7; ++w)
                s.words.push_back({0.16 * w, 0.16 * w + 0.12, w % 2 ? "bin" : "green"});
        sentences.push_back(s);
    }
    const std::vector<Configuration> configs = {
        {"truth", "the real trajectory", [](const std::vector<EvalSentence>& all, size_t i) { return all[i].truthC; }},
        {"mean", "a still mouth",
         [&](const std::vector<EvalSentence>& all, size_t i) { return Eigen::MatrixXd(Eigen::MatrixXd::Zero(all[i].truthC.rows(), n.d)); }},
    };
    const EvalResult r = evaluate(n.node, configs, sentences);
    for (const ConfigResult& c : r.configs) {
        ArticulationScores expected;
        for (size_t i = 0; i < 2; ++i)
            expected += scoreArticulation(sentences[i].words, 25.0, c.scores[i], static_cast<int>(sentences[i].truth.size()));
        EXPECT_EQ(c.articulation.realClosures, expected.realClosures) << c.name;
        EXPECT_EQ(c.articulation.reproducedClosures, expected.reproducedClosures) << c.name;
        EXPECT_EQ(c.articulation.falseClosures, expected.falseClosures) << c.name;
        EXPECT_EQ(c.articulation.peaksReached, expected.peaksReached) << c.name;
        EXPECT_EQ(c.articulation.widePeaks, expected.widePeaks) << c.name;
    }
    const ConfigResult& truth = r.configs[0];
    EXPECT_GT(truth.articulation.realClosures + truth.articulation.widePeaks, 0) << "the words were scored";
    EXPECT_EQ(truth.articulation.reproducedClosures, truth.articulation.realClosures) << "the truth closes where it closes";
    EXPECT_EQ(truth.articulation.peaksReached, truth.articulation.widePeaks);
    EvalResult pooled = r;
    pooled.pool(r);
    EXPECT_EQ(pooled.configs[0].articulation.realClosures, 2 * truth.articulation.realClosures);
    EXPECT_EQ(pooled.configs[0].articulation.widePeaks, 2 * truth.articulation.widePeaks);
}

// ---- the resynthesis line ----

TEST(ResynthFigures, JsonLineHasItsFieldsInOrderRoundedAndEscaped)
{
    ResynthFigures f;
    f.frames = 10;
    f.noFace = 2;
    f.undecodable = 1;
    f.psnr = {30.0, 36.12349, 33.0};
    f.compared.push_back({"re\"encode.mp4", {20.0, 21.0, 22.0}});
    f.compared.push_back({"empty.mp4", {}});
    f.addDetailUse(1.0, 0.5);
    f.addDetailUse(3.0, 0.25);
    EXPECT_EQ(f.meanDetailDistance(), 2.0);
    EXPECT_EQ(f.meanDetailWeight(), 0.375);
    EXPECT_TRUE(std::isnan(ResynthFigures().meanDetailDistance()));

    ResynthSettings s;
    s.clip = "dir/a\nb\x01.mpg";  // control characters are escaped, not dropped
    s.output = "out\xff.mp4";    // not UTF-8: replaced, not an exception
    s.photometric = "lut";
    s.filter = false;
    s.seconds = 1.23456;
    const std::string line = toJsonLine(f, s);
    EXPECT_EQ(line.find('\n'), std::string::npos);
    const auto j = nlohmann::ordered_json::parse(line);
    std::vector<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"clip", "output", "frames", "face_frames", "no_face", "undecodable", "psnr_mean",
                                              "psnr_min", "upper_ssim_mean", "upper_ssim_min", "parent", "filter",
                                              "photometric", "scale_fit", "colour_match", "mean_face", "seconds", "compare"}));
    EXPECT_EQ(j["clip"], "dir/a\nb\x01.mpg");
    EXPECT_EQ(j["frames"], 10);
    EXPECT_EQ(j["face_frames"], 3);
    EXPECT_EQ(j["no_face"], 2);
    EXPECT_EQ(j["undecodable"], 1);
    EXPECT_DOUBLE_EQ(j["psnr_mean"].get<double>(), 33.041);  // 99.12349 / 3 to 3 decimals
    EXPECT_EQ(j["psnr_min"], 30.0);
    EXPECT_TRUE(j["upper_ssim_mean"].is_null()) << "no SSIM measured";
    EXPECT_EQ(j["filter"], false);
    EXPECT_EQ(j["parent"], true);
    EXPECT_DOUBLE_EQ(j["seconds"].get<double>(), 1.235);
    ASSERT_EQ(j["compare"].size(), 2u);
    EXPECT_EQ(j["compare"][0]["video"], "re\"encode.mp4");
    EXPECT_EQ(j["compare"][0]["psnr_mean"], 21.0);
    EXPECT_EQ(j["compare"][0]["psnr_min"], 20.0);
    EXPECT_TRUE(j["compare"][1]["psnr_mean"].is_null());

    f.compared.clear();
    EXPECT_FALSE(nlohmann::json::parse(toJsonLine(f, s)).contains("compare")) << "only when videos were compared";
}

}  // namespace
}  // namespace hf::eval
