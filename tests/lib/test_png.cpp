// Tests of the PNG writer (lib/png). OpenCV's own decoder (imgcodecs, linked
// by this test only) is the independent reference: what we write must decode
// to exactly the matrix we wrote, channel order included.
#include "test_support.hpp"

#include "hierface/core/error.hpp"
#include "hierface/png/png_writer.hpp"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <string>
#include <vector>

using namespace hf;

namespace {

namespace fsys = std::filesystem;

// Random pixels (fixed seed): any channel swap or row misalignment shows.
cv::Mat randomImage(int rows, int cols, int type)
{
    cv::Mat m(rows, cols, type);
    cv::RNG rng(20240517);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
}

std::vector<std::string> filesIn(const std::string& dir)
{
    std::vector<std::string> names;
    for (const auto& e : fsys::directory_iterator(dir)) names.push_back(e.path().filename().string());
    return names;
}

bool identical(const cv::Mat& a, const cv::Mat& b)
{
    return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

}  // namespace

class PngRoundTrip : public ::testing::TestWithParam<int> {};

TEST_P(PngRoundTrip, DecodesToTheSamePixelsInOpenCvChannelOrder)
{
    const auto dir = test::scratchDir("png_round_trip_" + std::to_string(GetParam()));
    // Odd width: rows are not a multiple of 4 bytes.
    const cv::Mat image = randomImage(23, 37, GetParam());
    png::writePng(dir + "/a.png", image);
    EXPECT_TRUE(identical(cv::imread(dir + "/a.png", cv::IMREAD_UNCHANGED), image));
}

INSTANTIATE_TEST_SUITE_P(GreyBgrBgra, PngRoundTrip, ::testing::Values(CV_8UC1, CV_8UC3, CV_8UC4));

TEST(Png, KnownColourLandsInTheRightChannel)
{
    // Pure red in OpenCV's BGR order must be red in the file: decoded as
    // RGB by a reader that does not swap, channel 0 is 255.
    const auto dir = test::scratchDir("png_red");
    png::writePng(dir + "/red.png", cv::Mat(4, 5, CV_8UC3, cv::Scalar(0, 0, 255)));
    const cv::Mat bgr = cv::imread(dir + "/red.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(bgr.type(), CV_8UC3);
    EXPECT_EQ(bgr.at<cv::Vec3b>(2, 3), cv::Vec3b(0, 0, 255));
}

TEST(Png, WritesARegionOfALargerImage)
{
    // A ROI's rows are strided: each row must start at its own pointer.
    const auto dir = test::scratchDir("png_roi");
    const cv::Mat big = randomImage(40, 50, CV_8UC3);
    const cv::Mat roi = big(cv::Rect(7, 5, 21, 13));
    ASSERT_FALSE(roi.isContinuous());
    png::writePng(dir + "/roi.png", roi);
    EXPECT_TRUE(identical(cv::imread(dir + "/roi.png", cv::IMREAD_UNCHANGED), roi));
}

TEST(Png, CompressionLevelIsApplied)
{
    const auto dir = test::scratchDir("png_level");
    cv::Mat flat(120, 160, CV_8UC3, cv::Scalar(10, 200, 30));
    png::writePng(dir + "/store.png", flat, png::PngOptions{0});
    png::writePng(dir + "/best.png", flat, png::PngOptions{9});
    // Stored (level 0) keeps every byte of the 57600-byte image.
    EXPECT_GT(fsys::file_size(dir + "/store.png"), 57600u);
    EXPECT_LT(fsys::file_size(dir + "/best.png"), 2000u);
    EXPECT_TRUE(identical(cv::imread(dir + "/store.png", cv::IMREAD_UNCHANGED), flat));
    EXPECT_TRUE(identical(cv::imread(dir + "/best.png", cv::IMREAD_UNCHANGED), flat));
}

TEST(Png, ReplacesAnExistingFileAndLeavesNoTemporary)
{
    const auto dir = test::scratchDir("png_replace");
    png::writePng(dir + "/a.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)));
    const cv::Mat second = randomImage(9, 11, CV_8UC1);
    png::writePng(dir + "/a.png", second);
    EXPECT_TRUE(identical(cv::imread(dir + "/a.png", cv::IMREAD_UNCHANGED), second));
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"a.png"});
}

TEST(Png, RejectsImagesPngCannotHoldWithoutTouchingTheFile)
{
    const auto dir = test::scratchDir("png_reject");
    const std::string path = dir + "/x.png";
    const cv::Mat bad[] = {cv::Mat(), cv::Mat(4, 4, CV_16UC1, cv::Scalar(0)), cv::Mat(4, 4, CV_32FC3, cv::Scalar(0)),
                           cv::Mat(4, 4, CV_8UC2, cv::Scalar(0))};
    for (const auto& m : bad) {
        try {
            png::writePng(path, m);
            ADD_FAILURE() << "accepted type " << m.type();
        } catch (const InvalidArgument& e) {
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
        }
    }
    EXPECT_THROW(png::writePng(path, cv::Mat(4, 4, CV_8UC1), png::PngOptions{10}), InvalidArgument);
    EXPECT_TRUE(filesIn(dir).empty());
}

TEST(Png, UnwritableFolderIsAnIoErrorNamingTheFile)
{
    const auto dir = test::scratchDir("png_missing_dir");
    const std::string path = dir + "/no/such/folder/x.png";
    try {
        png::writePng(path, cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(7)));
        FAIL() << "wrote into a missing folder";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_TRUE(filesIn(dir).empty());
}
