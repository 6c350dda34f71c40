// Tests of lib/io: the HDF5 model container.
#include "hierface/core/error.hpp"
#include "hierface/core/paths.hpp"
#include "hierface/io/half_float.hpp"
#include "hierface/io/lazy_table.hpp"
#include "hierface/io/model_file.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>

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

// True when `p` lies in a mapping of the file `path` (/proc/self/maps).
static bool mappedFrom(const void* p, const std::string& path)
{
    std::ifstream maps("/proc/self/maps");
    const std::string file = fsys::canonical(path).string();
    const auto at = reinterpret_cast<std::uintptr_t>(p);
    for (std::string line; std::getline(maps, line);) {
        std::istringstream in(line);
        std::string range, perms, offset, dev, inode, name;
        in >> range >> perms >> offset >> dev >> inode >> name;
        const auto dash = range.find('-');
        const auto lo = std::stoull(range.substr(0, dash), nullptr, 16), hi = std::stoull(range.substr(dash + 1), nullptr, 16);
        if (at >= lo && at < hi) return name == file;
    }
    return false;
}

TEST(ModelFile, TablesAreMappedInPlaceAndOutliveTheReader)
{
    const auto path = hf::test::scratchDir("model_tables") + "/m.hface";
    const Eigen::MatrixXd values = counting(300, 70);  // 21 000 values: large enough to be aligned
    hf::io::Int8Rows small(4, 300);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 300; ++c) small(r, c) = static_cast<std::int8_t>((r * 300 + c) % 251 - 125);
    {
        auto w = ModelWriter::create(path);
        w.writeMatrix("/t/f32", values, true);
        w.writeMatrix("/t/f64", Eigen::MatrixXd(counting(300, 300)), false);  // chunked and compressed
        w.writeInt8Matrix("/t/i8", small);
        w.commit();
    }
    hf::io::FloatTable f32, f64;
    hf::io::Int8Table i8;
    {
        const ModelReader r(path);
        f32 = r.floatTable("/t/f32", 300, 70);
        f64 = r.floatTable("/t/f64");
        i8 = r.int8Table("/t/i8", 4, 300);
        EXPECT_NE(errorOf([&] { r.floatTable("/t/f32", 5, 5); }).find("/t/f32 is 300x70 but 5x5 was expected"),
                  std::string::npos);
        EXPECT_NE(errorOf([&] { r.int8Table("/t/f32"); }).find("8-bit integers"), std::string::npos);
        EXPECT_NE(errorOf([&] { r.floatTable("/t/none"); }).find("missing"), std::string::npos);
        EXPECT_NE(errorOf([&] { r.checkFloatTable("/t/f32", 300, 71); }).find("300x71 was expected"), std::string::npos);
    }
    // Contiguous float32 and int8 data are used where they lie in the file;
    // the compressed doubles are read into memory (converted once).
    EXPECT_TRUE(mappedFrom(f32.data(), path));
    EXPECT_TRUE(mappedFrom(i8.data(), path));
    EXPECT_FALSE(mappedFrom(f64.data(), path));
    // Replacing the file (writers rename a new one over it) does not touch
    // the tables, which outlive their reader.
    writeSample(path);
    EXPECT_EQ(f32, values.cast<float>());
    EXPECT_EQ(f64, counting(300, 300).cast<float>());
    EXPECT_EQ(i8, small);
    const hf::io::FloatTable copy = f32;  // copies share the storage
    EXPECT_EQ(copy.data(), f32.data());
}

TEST(ModelFile, LazyTablesCheckHeadersAtOnceAndReadValuesOnFirstUse)
{
    HF_REQUIRE_PYTHON_MODULE("h5py");  // to find the chunk to damage
    const auto path = hf::test::scratchDir("model_lazy") + "/m.hface";
    {
        auto w = ModelWriter::create(path);
        w.writeMatrix("/t/good", counting(300, 300), false);
        w.writeMatrix("/t/damaged", counting(300, 300), false);
        w.commit();
    }
    ASSERT_TRUE(hf::test::damageFirstChunk(path, "/t/damaged"));
    const ModelReader r(path);
    // A missing table or one of the wrong shape fails at once.
    EXPECT_NE(errorOf([&] { hf::io::LazyTable<float>(r, "/t/none", -1, -1); }).find("/t/none is missing"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { hf::io::LazyTable<float>(r, "/t/good", 300, 2); }).find("300x2 was expected"),
              std::string::npos);
    const hf::io::LazyTable<float> good(r, "/t/good", 300, 300), damaged(r, "/t/damaged", 300, 300);
    EXPECT_FALSE(good.fetched());
    EXPECT_FALSE(damaged.fetched());
    EXPECT_EQ(good.get(), counting(300, 300).cast<float>());
    EXPECT_TRUE(good.fetched());
    // Values that cannot be read are an error when needed, every time.
    for (int attempt = 0; attempt < 2; ++attempt) {
        const std::string msg = errorOf([&] { damaged.get(); });
        EXPECT_NE(msg.find("cannot read dataset /t/damaged"), std::string::npos) << msg;
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
    }
    EXPECT_FALSE(damaged.fetched());
}

TEST(HalfFloat, RoundsToNearestEvenAndWidensExactly)
{
    using hf::io::floatToHalf;
    using hf::io::halfToFloat;
    EXPECT_EQ(floatToHalf(1.0f), 0x3c00);
    EXPECT_EQ(floatToHalf(-2.0f), 0xc000);
    EXPECT_EQ(floatToHalf(65504.0f), 0x7bff);
    EXPECT_EQ(floatToHalf(65520.0f), 0x7c00);  // rounds up to infinity
    EXPECT_EQ(floatToHalf(0.0f), 0x0000);
    EXPECT_EQ(floatToHalf(-0.0f), 0x8000);
    EXPECT_EQ(floatToHalf(std::ldexp(1.0f, -24)), 0x0001);  // smallest subnormal
    EXPECT_EQ(floatToHalf(std::ldexp(1.0f, -25)), 0x0000);  // a tie: to even (0)
    EXPECT_EQ(floatToHalf(std::ldexp(3.0f, -25)), 0x0002);  // a tie: to even (2)
    EXPECT_EQ(floatToHalf(1.0f + std::ldexp(1.0f, -11)), 0x3c00);  // a tie: to even
    EXPECT_EQ(floatToHalf(1.0f + std::ldexp(3.0f, -11)), 0x3c02);  // a tie: to even
    EXPECT_TRUE(std::isnan(halfToFloat(floatToHalf(std::nanf("")))));
    EXPECT_EQ(halfToFloat(0x7c00), std::numeric_limits<float>::infinity());
    // Every finite half widens exactly and rounds back to itself.
    for (std::uint32_t h = 0; h < 0x10000; ++h) {
        if ((h & 0x7c00u) == 0x7c00u) continue;
        const float f = halfToFloat(static_cast<std::uint16_t>(h));
        ASSERT_EQ(floatToHalf(f), h) << h;
        if (h & 0x7c00u) ASSERT_EQ(std::ldexp(1.0 + (h & 0x3ff) / 1024.0, int((h >> 10) & 0x1f) - 15) * ((h & 0x8000) ? -1 : 1), f);
    }
    // Values between are within half a step (relative 2^-11).
    for (float x = 1e-3f; x < 6e4f; x *= 1.37f)
        EXPECT_LE(std::abs(halfToFloat(floatToHalf(x)) - x), std::ldexp(x, -11)) << x;
}

TEST(ModelFile, Float16TablesAreMappedAndReadableByH5py)
{
    const auto dir = hf::test::scratchDir("model_f16");
    const auto path = dir + "/m.hface";
    const Eigen::MatrixXf values = counting(100, 40).cast<float>() / 7.0f;
    {
        auto w = ModelWriter::create(path);
        w.writeFloat16Matrix("/t/h", values);
        w.writeMatrix("/t/f", values.cast<double>(), true);
        w.commit();
    }
    const ModelReader r(path);
    EXPECT_TRUE(r.isFloat16("/t/h"));
    EXPECT_FALSE(r.isFloat16("/t/f"));
    const hf::io::HalfTable h = r.halfTable("/t/h", 100, 40);
    EXPECT_TRUE(mappedFrom(h.data(), path));
    for (int i = 0; i < 100; ++i)
        for (int j = 0; j < 40; ++j) ASSERT_EQ(h(i, j), hf::io::floatToHalf(values(i, j))) << i << "," << j;
    // A float reader converts (libhdf5), so older readers still work.
    const hf::io::FloatTable wide = r.floatTable("/t/h");
    EXPECT_EQ(wide(99, 39), hf::io::halfToFloat(hf::io::floatToHalf(values(99, 39))));
    EXPECT_NE(errorOf([&] { r.halfTable("/t/f"); }).find("float16"), std::string::npos);
    if (!hf::test::havePythonModule("h5py")) return;
    const auto script = dir + "/check.py";
    std::ofstream(script) << "import h5py, sys, numpy\n"
                             "d = h5py.File(sys.argv[1], 'r')['/t/h']\n"
                             "assert d.dtype == numpy.float16, d.dtype\n"
                             "assert d.shape == (100, 40) and abs(float(d[99, 39]) - (990 + 39) / 7) < 0.3, d[99, 39]\n";
    EXPECT_EQ(std::system(("/usr/bin/python3 " + script + " " + path).c_str()), 0);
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
