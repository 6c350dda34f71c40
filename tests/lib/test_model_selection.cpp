// lib/speech2face model selection: on sentences drawn from a known number of
// Gaussian states (held for a few frames each, as phones are), the held-out
// NLL falls until k reaches that number and then flattens, so the plateau
// is that k; the choice rule itself on hand-made rows; the fit / held-out
// split of a model's own training frames.
#include "hierface/core/error.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/speech2face/model_selection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace hf;
using namespace hf::speech2face;

namespace {

constexpr int kStates = 4;

// Sentences of c (d = 3) from kStates states at the corners of a square
// (±6 in the first two dimensions, unit noise; the third is noise only, so
// energy 0.9 keeps two modes), each state held 4..10 frames. Every fifth
// sentence has a run of no-face (NaN) frames in the middle.
std::vector<Eigen::MatrixXd> squareSentences(int count, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_int_distribution<int> dur(4, 10), next(0, kStates - 1);
    const double corner[kStates][2] = {{-6, -6}, {-6, 6}, {6, -6}, {6, 6}};
    std::vector<Eigen::MatrixXd> out;
    for (int s = 0; s < count; ++s) {
        Eigen::MatrixXd c(100, 3);
        int t = 0;
        while (t < c.rows()) {
            const int q = next(rng);
            for (int k = dur(rng); k > 0 && t < c.rows(); --k, ++t)
                c.row(t) << corner[q][0] + noise(rng), corner[q][1] + noise(rng), noise(rng);
        }
        if (s % 5 == 4) c.middleRows(40, 6).setConstant(std::nan(""));
        out.push_back(c);
    }
    return out;
}

const SelectionRow& rowOf(const std::vector<SelectionRow>& rows, const std::string& model, double energy, int k)
{
    for (const auto& r : rows)
        if (r.model == model && r.energy == energy && r.k == k) return r;
    throw std::runtime_error("no row " + model + " k " + std::to_string(k));
}

SelectionRow handRow(const std::string& model, double energy, int k, double heldOut)
{
    SelectionRow r;
    r.model = model;
    r.energy = energy;
    r.k = k;
    r.heldOutNll = heldOut;
    return r;
}

}  // namespace

TEST(ModelSelection, PlateauIsTheNumberOfStatesTheDataWasDrawnFrom)
{
    SelectionData data;
    data.fit = squareSentences(12, 3);
    data.heldOut = squareSentences(4, 4);
    SelectionGrid grid;
    grid.ks = {1, 2, 4, 8};
    grid.energies = {0.9, 1.0};
    grid.restarts = 2;
    grid.iterations = 20;
    int lines = 0;
    const auto rows = runSelection(data, grid, [&](const std::string&) { ++lines; });

    // Energy first, then hmm before gmm, then k as given.
    ASSERT_EQ(rows.size(), 16u);
    EXPECT_EQ(rows[0].model, "hmm");
    EXPECT_EQ(rows[4].model, "gmm");
    EXPECT_EQ(rows[8].energy, 1.0);
    EXPECT_EQ(rows[1].k, 2);
    EXPECT_EQ(lines, 16 * (grid.restarts + 1));  // a line per restart and per fit
    for (const auto& r : rows) {
        EXPECT_EQ(r.dims, r.energy == 0.9 ? 2 : 3) << r.model << " k " << r.k;
        EXPECT_GE(r.worstTrainNll, r.trainNll - 1e-12);
        EXPECT_TRUE(std::isfinite(r.heldOutNll));
    }
    for (const char* model : {"hmm", "gmm"})
        for (double energy : grid.energies) {
            // Too few states merge corners: clearly worse on unseen sentences.
            EXPECT_GT(rowOf(rows, model, energy, 2).heldOutNll, rowOf(rows, model, energy, 4).heldOutNll + 0.5)
                << model << " " << energy;
            EXPECT_GT(rowOf(rows, model, energy, 1).heldOutNll, rowOf(rows, model, energy, 2).heldOutNll + 0.5);
        }
    const auto choices = chooseFromSelection(rows);
    ASSERT_EQ(choices.size(), 4u);
    for (const auto& c : choices) EXPECT_EQ(c.plateauK, kStates) << c.model << " energy " << c.energy;
}

TEST(ModelSelection, RefusesTooFewFitFramesOrNoHeldOutFace)
{
    SelectionData data;
    data.fit = squareSentences(1, 5);
    data.heldOut = {Eigen::MatrixXd::Constant(20, 3, std::nan(""))};
    SelectionGrid grid;
    grid.ks = {2};
    grid.energies = {1.0};
    EXPECT_THROW(runSelection(data, grid, [](const std::string&) {}), DataError);  // no held-out face
    data.heldOut = squareSentences(1, 6);
    grid.ks = {2, 200};  // 100 fit frames
    EXPECT_THROW(runSelection(data, grid, [](const std::string&) {}), DataError);
}

TEST(ModelSelection, ChoosesTheBestAndTheSmallestKWithin95PercentOfTheFall)
{
    // hmm 0.5: fall from k 2 (10) to the best, k 16 (5.95), is 4.05; 95 % of
    // it is reached at 6.1525, first by k 4 (6.1), though k 8 is lower.
    // Rows come unsorted and interleaved with another group.
    const std::vector<SelectionRow> rows = {
        handRow("hmm", 0.5, 8, 6.0),  handRow("gmm", 0.5, 3, 4.0),  handRow("hmm", 0.5, 2, 10.0),
        handRow("hmm", 0.5, 16, 5.95), handRow("gmm", 0.5, 1, 9.0), handRow("hmm", 0.5, 4, 6.1),
        handRow("hmm", 0.8, 2, 7.0),  // a group of one row
    };
    const auto choices = chooseFromSelection(rows);
    ASSERT_EQ(choices.size(), 3u);
    EXPECT_EQ(choices[0].model, "hmm");
    EXPECT_EQ(choices[0].energy, 0.5);
    EXPECT_EQ(choices[0].bestK, 16);
    EXPECT_DOUBLE_EQ(choices[0].bestNll, 5.95);
    EXPECT_EQ(choices[0].plateauK, 4);
    // gmm: k 1 -> 3 falls 5, all of it at k 3 (its rows are out of order).
    EXPECT_EQ(choices[1].model, "gmm");
    EXPECT_EQ(choices[1].bestK, 3);
    EXPECT_EQ(choices[1].plateauK, 3);
    EXPECT_EQ(choices[2].energy, 0.8);
    EXPECT_EQ(choices[2].bestK, 2);
    EXPECT_EQ(choices[2].plateauK, 2);
}

TEST(ModelSelection, SplitsAModelsClipsIntoFitAndEveryNthHeldOut)
{
    // Five clips of 4 video frames at 25 Hz; node 0 has c = clip * 10 + frame.
    model::SpeakerModel m;
    m.corpus.fps = 25.0;
    io::RowMatrix<float> params(20, 1);
    for (int clip = 0; clip < 5; ++clip) {
        m.corpus.clipIds.push_back("c" + std::to_string(clip));
        m.corpus.clipFrames.push_back(4);
        for (int f = 0; f < 4; ++f) {
            m.corpus.frameClip.push_back(clip);
            m.corpus.frameIndex.push_back(f);
            params(clip * 4 + f, 0) = static_cast<float>(clip * 10 + f);
        }
    }
    m.nodes.resize(1);
    m.nodes[0].name = "mouth";
    m.nodes[0].trainingParamsTable = io::LazyTable<float>(io::FloatTable(params));

    const SelectionData data = selectionDataOf(m, {0}, 2);
    ASSERT_EQ(data.fit.size(), 3u);
    ASSERT_EQ(data.heldOut.size(), 2u);
    EXPECT_EQ(data.heldOutIds, (std::vector<std::string>{"c1", "c3"}));
    // 4 frames at 25 Hz = 8 frames at 50 Hz, every other one halfway.
    ASSERT_EQ(data.heldOut[1].rows(), 8);
    EXPECT_DOUBLE_EQ(data.heldOut[1](0, 0), 30.0);
    EXPECT_DOUBLE_EQ(data.heldOut[1](3, 0), 31.5);
    EXPECT_DOUBLE_EQ(data.fit[2](7, 0), 43.0);  // clip 4, past its last frame: held
    EXPECT_TRUE(selectionDataOf(m, {0}, 6).heldOut.empty());
    EXPECT_THROW(selectionDataOf(m, {0}, 1), InvalidArgument);
}
