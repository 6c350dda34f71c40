// Tests of lib/io: the HDF5 model container.
#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/io/model_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace fsys = std::filesystem;
using hf::io::ModelReader;
using hf::io::ModelWriter;

namespace {

Eigen::MatrixXd counting(int rows, int cols)
{
    // m(r, c) = 10 r + c: any transposition shows up at once.
    Eigen::MatrixXd m(rows, cols);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) m(r, c) = 10.0 * r + c;
    return m;
}

std::string writeSample(const std::string& path)
{
    auto w = ModelWriter::create(path);
    w.resetGroup("/speech");
    w.writeMatrix("/speech/basis", counting(3, 5));
    w.writeVector("/speech/mean", Eigen::VectorXd::LinSpaced(3, 1, 3));
    w.writeIntVector("/nodes/mouth/indices", {48, 49, 50});
    w.setAttribute("/speech", "cmn", std::string("utterance"));
    w.setAttribute("/speech", "energy", 0.98);
    w.setAttribute("/speech", "count", std::int64_t{1234});
    const std::string id = w.modelId();
    w.commit();
    return id;
}

template <typename F>
std::string errorOf(F&& f)
{
    try {
        f();
    } catch (const hf::Error& e) {
        return e.what();
    }
    return "(no error)";
}

}  // namespace

TEST(ModelFile, RoundTrip)
{
    const auto path = hf::test::scratchDir("model_rt") + "/m.hface";
    const auto id = writeSample(path);
    ModelReader r(path);
    EXPECT_EQ(r.modelId(), id);
    EXPECT_EQ(id.size(), 16u);
    EXPECT_EQ(r.formatVersion(), hf::io::kModelFormatVersion);
    EXPECT_TRUE(r.has("/speech"));
    EXPECT_TRUE(r.has("/nodes/mouth/indices"));
    EXPECT_FALSE(r.has("/synth/hmcm"));
    EXPECT_EQ(r.readMatrix("/speech/basis"), counting(3, 5));
    EXPECT_EQ(r.readVector("/speech/mean", 3), Eigen::VectorXd::LinSpaced(3, 1, 3));
    EXPECT_EQ(r.readIntVector("/nodes/mouth/indices"), (std::vector<int>{48, 49, 50}));
    EXPECT_EQ(r.stringAttribute("/speech", "cmn"), "utterance");
    EXPECT_DOUBLE_EQ(r.doubleAttribute("/speech", "energy"), 0.98);
    EXPECT_EQ(r.intAttribute("/speech", "count"), 1234);
    const auto kids = r.children("/");
    EXPECT_NE(std::find(kids.begin(), kids.end(), "speech"), kids.end());
    EXPECT_NE(std::find(kids.begin(), kids.end(), "nodes"), kids.end());
}

TEST(ModelFile, Float32StorageAndLargeCompressedArrays)
{
    const auto path = hf::test::scratchDir("model_f32") + "/m.hface";
    Eigen::MatrixXd big = Eigen::MatrixXd::Random(300, 400);
    {
        auto w = ModelWriter::create(path);
        w.writeMatrix("/nodes/face/texture_basis", big, true);
        w.writeMatrix("/nodes/face/texture_basis64", big, false);
        w.commit();
    }
    ModelReader r(path);
    EXPECT_LT((r.readMatrix("/nodes/face/texture_basis") - big).cwiseAbs().maxCoeff(), 1e-6);
    EXPECT_EQ(r.readMatrix("/nodes/face/texture_basis64"), big);
    // float32 is stored at 4 bytes per value (contiguous), the double copy
    // compressed: together less than 12 bytes per value.
    EXPECT_LT(fsys::file_size(path), 300u * 400u * (4u + 8u));
}

TEST(ModelFile, WrongDimensionsNameTheDataset)
{
    const auto path = hf::test::scratchDir("model_dims") + "/m.hface";
    writeSample(path);
    ModelReader r(path);
    const auto msg = errorOf([&] { r.readMatrix("/speech/basis", 5, 3); });
    EXPECT_NE(msg.find("/speech/basis is 3x5 but 5x3 was expected"), std::string::npos) << msg;
    EXPECT_NE(errorOf([&] { r.readVector("/speech/mean", 4); }).find("3 values but 4"), std::string::npos);
    EXPECT_NE(errorOf([&] { r.readVector("/speech/basis"); }).find("should be a vector"), std::string::npos);
    EXPECT_NE(errorOf([&] { r.readMatrix("/speech/missing"); }).find("missing"), std::string::npos);
    EXPECT_NE(errorOf([&] { r.require("/tracker"); }).find("no /tracker group"), std::string::npos);
    EXPECT_NE(errorOf([&] { r.intAttribute("/speech", "energy"); }).find("not an integer"), std::string::npos);
}

TEST(ModelFile, CorruptForeignAndTruncatedFilesAreRejected)
{
    const auto dir = hf::test::scratchDir("model_bad");
    EXPECT_THROW(ModelReader(dir + "/absent.hface"), hf::IoError);

    const auto text = dir + "/text.hface";
    hf::writeTextAtomically(text, "this is not a model\n");
    EXPECT_NE(errorOf([&] { ModelReader r(text); }).find("not an HDF5 file"), std::string::npos);

    // An HDF5 file that is not ours.
    const auto foreign = dir + "/foreign.h5";
    {
        auto w = ModelWriter::create(foreign);
        w.commit();
    }
    {
        // Overwrite the magic to simulate another program's HDF5 file.
        auto w = ModelWriter::update(foreign);
        w.setAttribute("/", "magic", std::string("something-else"));
        w.commit();
    }
    EXPECT_NE(errorOf([&] { ModelReader r(foreign); }).find("without the hierface-model magic"), std::string::npos);

    // Unknown version.
    const auto future = dir + "/future.hface";
    writeSample(future);
    {
        auto w = ModelWriter::update(future);
        w.setAttribute("/", "format_version", std::int64_t{99});
        w.commit();
    }
    EXPECT_NE(errorOf([&] { ModelReader r(future); }).find("version 99 is not supported"), std::string::npos);

    // Truncated: keep the first half of a valid file.
    const auto good = dir + "/good.hface";
    writeSample(good);
    const auto bytes = hf::readTextFile(good);
    const auto cut = dir + "/cut.hface";
    hf::writeTextAtomically(cut, bytes.substr(0, bytes.size() / 2));
    EXPECT_THROW(
        {
            ModelReader r(cut);
            r.readMatrix("/speech/basis");
        },
        hf::FormatError);
}

TEST(ModelFile, UncommittedWriterLeavesTargetUntouched)
{
    const auto dir = hf::test::scratchDir("model_atomic");
    const auto path = dir + "/m.hface";
    const auto id = writeSample(path);
    const auto before = hf::readTextFile(path);
    {
        auto w = ModelWriter::create(path);
        w.writeMatrix("/speech/basis", counting(2, 2));
        // destroyed without commit(), e.g. by an exception during a build
    }
    EXPECT_EQ(hf::readTextFile(path), before);
    int files = 0;
    for (const auto& e : fsys::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 1) << "temporary file left behind";
    EXPECT_EQ(ModelReader(path).modelId(), id);
}

TEST(ModelFile, UpdateKeepsOtherGroupsAndTheModelId)
{
    const auto path = hf::test::scratchDir("model_update") + "/m.hface";
    const auto id = writeSample(path);
    {
        auto w = ModelWriter::update(path);
        w.resetGroup("/synth/sam");
        w.writeVector("/synth/sam/weights", Eigen::VectorXd::Ones(4));
        w.resetGroup("/nodes");  // replaced: old content must vanish
        w.commit();
    }
    ModelReader r(path);
    EXPECT_EQ(r.modelId(), id);
    EXPECT_EQ(r.readMatrix("/speech/basis"), counting(3, 5));
    EXPECT_EQ(r.readVector("/synth/sam/weights").size(), 4);
    EXPECT_TRUE(r.has("/nodes"));
    EXPECT_FALSE(r.has("/nodes/mouth"));
}

TEST(ModelFile, H5pyReadsArraysTheRightWayRound)
{
    HF_REQUIRE_PYTHON_MODULE("h5py");  // Debian's python3-h5py
    const auto dir = hf::test::scratchDir("model_h5py");
    const auto path = dir + "/m.hface";
    writeSample(path);
    const auto script = dir + "/check.py";
    std::ofstream(script) << "import h5py, sys\n"
                             "f = h5py.File(sys.argv[1], 'r')\n"
                             "assert f.attrs['magic'].decode() == 'hierface-model', f.attrs['magic']\n"
                             "b = f['/speech/basis'][()]\n"
                             "assert b.shape == (3, 5), b.shape\n"
                             "assert b[2, 4] == 24 and b[1, 0] == 10, b\n"
                             "assert f['/speech'].attrs['cmn'].decode() == 'utterance'\n"
                             "assert list(f['/nodes/mouth/indices'][()]) == [48, 49, 50]\n"
                             "print('ok')\n";
    EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + path).c_str()), 0);

    // A file in HDF5's old format (h5py's default, no metadata checksums) is
    // refused before libhdf5 parses it, even with our magic in place.
    const auto old = dir + "/old.hface";
    const auto make = dir + "/make.py";
    std::ofstream(make) << "import h5py, sys\n"
                           "f = h5py.File(sys.argv[1], 'w', libver='earliest')\n"
                           "f.attrs['magic'] = 'hierface-model'\n"
                           "f.attrs['format_version'] = 1\n"
                           "f.attrs['model_id'] = '0123456789abcdef'\n"
                           "f.close()\n";
    ASSERT_EQ(std::system(("/usr/bin/python3 " + make + " " + old).c_str()), 0);
    EXPECT_NE(errorOf([&] { ModelReader r(old); }).find("pre-1.8 format"), std::string::npos);
}
