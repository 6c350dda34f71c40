// `hierface build` and `hierface inspect` run as a user would, on a small
// synthetic corpus with exact landmarks: the written model reads back with
// inspect and h5py, other groups of an existing model are kept, bad input
// fails with one sentence and leaves no file behind; landmarks tracked now go
// to the user cache (beside the clips only with --beside-clips) and are
// reused; and on GRID when the corpus is present.
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fsys = std::filesystem;

namespace {

using hf::test::runTool;

class BuildTool : public ::testing::Test {
protected:
    static void SetUpTestSuite()
    {
        dir_ = hf::test::scratchDir("tool-build");
        const auto r = runTool("synthetic " + dir_ + "/corpus --clips 3 --seed 5", dir_);
        ASSERT_EQ(r.status, 0) << r.err;
    }
    static std::string dir_;
};
std::string BuildTool::dir_;

TEST_F(BuildTool, WritesAModelThatInspectAndH5pyRead)
{
    const std::string model = dir_ + "/m2.hface";
    const auto r = runTool("build " + dir_ + "/corpus --no-synth --landmarks " + dir_ + "/corpus/truth -o " + model, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("frames: 225 used"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("peak memory"), std::string::npos) << r.out;
    const hf::model::SpeakerModel m = hf::model::SpeakerModel::load(model);
    EXPECT_EQ(m.nodes.size(), 2u);
    EXPECT_EQ(m.corpus.clipIds.size(), 3u);
    EXPECT_EQ(m.sampling, hf::shape::Interpolation::Cubic);  // the default --sampling
    // The default --detail: the mouth every 4th training frame, the face every 8th.
    EXPECT_EQ(m.node("mouth").detail.rows(), (225 + 3) / 4);
    EXPECT_EQ(m.node("face").detail.rows(), (225 + 7) / 8);
    EXPECT_NE(r.out.find("detail: node mouth"), std::string::npos) << r.out;

    const auto in = runTool("inspect " + model, dir_);
    ASSERT_EQ(in.status, 0) << in.err;
    for (const char* s : {"node face", "node mouth", "appearance", "colour LUT  225 rows", "mouth-open"})
        EXPECT_NE(in.out.find(s), std::string::npos) << s << "\n" << in.out;

    // h5py (Debian's python3-h5py) reads the arrays the right way round.
    const std::string py = dir_ + "/read.py";
    std::ofstream(py) << "import h5py, sys\n"
                         "f = h5py.File(sys.argv[1], 'r')\n"
                         "n = f['/nodes/mouth']\n"
                         "b = n['grey/basis']\n"
                         "assert b.shape[0] == n['grey/mean'].shape[0], b.shape\n"
                         "assert n['triangles'].shape[0] % 3 == 0\n"
                         "assert n['lut/y'].shape[0] == 225, n['lut/y'].shape\n"
                         "assert n['lut/y'].dtype == 'float16', n['lut/y'].dtype  # the default --lut\n"
                         "assert n['training_params'].shape == (225, n['appearance/eigenvalues'].shape[0])\n"
                         "print('ok', f.attrs['magic'].decode())\n";
    HF_REQUIRE_PYTHON_MODULE("h5py");
    const int st = std::system(("/usr/bin/python3 " + py + " " + model + " > " + dir_ + "/py.out 2>&1").c_str());
    std::ifstream o(dir_ + "/py.out");
    const std::string text((std::istreambuf_iterator<char>(o)), {});
    EXPECT_EQ(st, 0) << text;
    EXPECT_NE(text.find("ok hierface-model"), std::string::npos) << text;
}

// One command makes a complete model: the appearance model, then /speech
// and /synth from the same clips, with progress per iteration; --no-synth
// skips them (and warns that an existing /synth no longer matches).
TEST_F(BuildTool, TrainsTheSynthesisPartUnlessToldNotTo)
{
    const std::string model = dir_ + "/full.hface";
    const std::string args = "build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth -o " + model;
    auto r = runTool(args + " --states 6 --clusters 6 --restarts 1 --iterations 3", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("hmcm: restart 1 iteration 3"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("sam: restart 1 iteration 3"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("HMCM 6 states"), std::string::npos) << r.out;
    {
        const hf::io::ModelReader reader(model);
        EXPECT_TRUE(reader.has("/nodes/mouth"));
        EXPECT_TRUE(reader.has("/speech"));
        EXPECT_TRUE(reader.has("/synth/hmcm"));
        EXPECT_TRUE(reader.has("/synth/sam"));
    }
    // The retrain-only command still works on it.
    r = runTool("synth " + model + " " + dir_ + "/corpus --states 4 --no-sam --restarts 1 --iterations 2", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("HMCM 4 states"), std::string::npos) << r.out;
    EXPECT_FALSE(hf::io::ModelReader(model).has("/synth/sam"));

    r = runTool(args + " --no-synth", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("hmcm:"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("keeps its /synth"), std::string::npos) << r.err;

    const std::string bare = dir_ + "/bare.hface";
    r = runTool("build " + dir_ + "/corpus --no-synth --landmarks " + dir_ + "/corpus/truth -o " + bare, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    const hf::io::ModelReader reader(bare);
    EXPECT_FALSE(reader.has("/synth"));
    EXPECT_FALSE(reader.has("/speech"));
}

// Training the synthesis part can fail after the appearance model is
// written (too few frames for the states asked for): one sentence saying
// both, and how to go on.
TEST_F(BuildTool, SaysTheAppearanceModelIsWrittenWhenSynthesisTrainingFails)
{
    const std::string model = dir_ + "/half.hface";
    const auto r = runTool("build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth -o " + model +
                               " --states 5000 --restarts 1 --iterations 2", dir_);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_NE(r.err.find("the appearance model is written to " + model), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--no-synth"), std::string::npos) << r.err;
    EXPECT_TRUE(hf::io::ModelReader(model).has("/nodes/mouth"));
}

// The landmark files beside the clips of corpus/video.
int filesBesideTheClips(const std::string& corpus)
{
    int n = 0;
    for (const auto& e : fsys::directory_iterator(corpus + "/video")) n += e.path().extension() == ".landmarks";
    return n;
}

TEST_F(BuildTool, TrackedLandmarksGoToTheUserCacheUnlessAsked)
{
    const std::string cached = dir_ + "/cached", beside = dir_ + "/beside";
    for (const auto& [corpus, seed] : {std::pair{cached, "6"}, std::pair{beside, "7"}}) {
        const auto r = runTool("synthetic " + corpus + " --clips 1 --seed " + seed, dir_);
        ASSERT_EQ(r.status, 0) << r.err;
    }
    auto r = runTool("build " + cached + " --no-synth --layout model1 -o " + dir_ + "/c.hface", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("1 clips (1 tracked now)"), std::string::npos) << r.err;
    EXPECT_EQ(filesBesideTheClips(cached), 0) << "build wrote into the user's corpus";
    r = runTool("build " + cached + " --no-synth --layout model1 -o " + dir_ + "/c.hface", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("1 clips (0 tracked now)"), std::string::npos) << "the cached file was not reused: " << r.err;

    r = runTool("build " + beside + " --no-synth --layout model1 --beside-clips -o " + dir_ + "/b.hface", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(filesBesideTheClips(beside), 1);
    r = runTool("build " + beside + " --no-synth --layout model1 -o " + dir_ + "/b.hface", dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("1 clips (0 tracked now)"), std::string::npos) << "the file beside the clip was not read: " << r.err;
}

TEST_F(BuildTool, KeepsTheOtherGroupsOfAnExistingModel)
{
    const std::string model = dir_ + "/keep.hface";
    auto r = runTool("speech " + dir_ + "/corpus -o " + model, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string id = hf::io::ModelReader(model).modelId();
    r = runTool("build " + dir_ + "/corpus --no-synth --landmarks " + dir_ + "/corpus/truth --layout model1 --lut float32 --sampling bilinear --no-detail -o " +
                    model, dir_);
    ASSERT_EQ(r.status, 0) << r.err;
    const hf::io::ModelReader reader(model);
    EXPECT_TRUE(reader.has("/speech"));
    EXPECT_TRUE(reader.has("/nodes/eye_l"));
    EXPECT_FALSE(reader.isFloat16("/nodes/eye_l/lut/y")) << "--lut float32";
    EXPECT_EQ(reader.stringAttribute("/nodes", "sampling"), "bilinear");
    EXPECT_FALSE(reader.has("/nodes/mouth/detail")) << "--no-detail";
    EXPECT_EQ(reader.modelId(), id);
}

TEST_F(BuildTool, BadInputFailsWithOneSentenceAndNoFile)
{
    const std::string model = dir_ + "/bad.hface";
    struct Case {
        std::string args, expect;
    };
    const std::vector<Case> cases = {
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth", "-o MODEL"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --layout nosuch.layout -o " + model, "nosuch.layout"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/nowhere -o " + model, "landmark file"},
        {"build " + dir_ + "/nowhere -o " + model, "nowhere"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --energy 2 -o " + model, "energy"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --lut float64 -o " + model, "float64"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --sampling nearest -o " + model, "nearest"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --detail mouth:x -o " + model, "mouth:x"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --detail chin -o " + model, "chin"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --states 0 -o " + model, "states"},
        {"build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --default-method nosuch -o " + model, "nosuch"},
        {"inspect " + dir_ + "/nothing.hface", "nothing.hface"},
    };
    for (const auto& c : cases) {
        const auto r = runTool(c.args, dir_);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
        EXPECT_FALSE(fsys::exists(model)) << c.args;
    }
    // A layout naming a point that does not exist.
    std::ofstream(dir_ + "/wrong.layout") << "hierface-layout 1\nnode face\n  points 0-70\nend\n";
    const auto r = runTool("build " + dir_ + "/corpus --landmarks " + dir_ + "/corpus/truth --layout " + dir_ +
                               "/wrong.layout -o " + model, dir_);
    EXPECT_NE(r.status, 0);
    EXPECT_NE(r.err.find("wrong.layout:3"), std::string::npos) << r.err;
    EXPECT_FALSE(fsys::exists(model));
}

}  // namespace
