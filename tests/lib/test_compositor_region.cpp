// lib/render Compositor with a region: only the convex hull of the region's
// landmarks is pasted (feathered inwards), and the background warp moves
// only those landmarks, so the footage keeps its own eyes and brows; the
// region's text form.
#include "hierface/core/error.hpp"
#include "hierface/render/compositor.hpp"
#include "hierface/synthetic/face_model.hpp"
#include "hierface/texture/forehead.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

using hf::Landmarks;
using hf::render::Compositor;
using hf::render::CompositorOptions;

namespace {

Landmarks faceShape(double open = 0.0)
{
    hf::synthetic::FaceParams p;
    p.open = open;
    return hf::synthetic::FaceModel().shape(p);
}

// A uniform face (colour `rgb`, alpha = hull of the landmarks + forehead).
cv::Mat uniformFace(const Landmarks& s, cv::Vec3b rgb, cv::Size size = {360, 288})
{
    cv::Mat face(size, CV_8UC4, cv::Scalar(rgb[0], rgb[1], rgb[2], 0));
    const auto ext = hf::texture::withVirtualForehead(s);
    std::vector<cv::Point2f> pts, hull;
    for (int i = 0; i < ext.rows(); ++i) pts.emplace_back(float(ext(i, 0)), float(ext(i, 1)));
    cv::convexHull(pts, hull);
    std::vector<cv::Point> poly;
    for (const auto& p : hull) poly.emplace_back(int(std::lround(p.x)), int(std::lround(p.y)));
    cv::Mat alpha(size, CV_8UC1, cv::Scalar(0));
    cv::fillConvexPoly(alpha, poly, cv::Scalar(255));
    cv::insertChannel(alpha, face, 3);
    return face;
}

// A textured background: every pixel different, so a warp shows.
cv::Mat texturedBackground(cv::Size size = {360, 288})
{
    cv::Mat bg(size, CV_8UC3);
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x)
            bg.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar((x * 7 + y * 3) % 200 + 20), uchar((x * 2 + y * 5) % 180 + 40), 90);
    return bg;
}

cv::Point at(const Landmarks& s, int i) { return {int(std::lround(s(i, 0))), int(std::lround(s(i, 1)))}; }

const std::vector<int> kMouthNode = hf::render::parseRegion("48-67,31-35,4-12");  // model 2's mouth node

}  // namespace

TEST(CompositorRegion, OnlyTheRegionIsPastedAndTheEyesAndBrowsStay)
{
    const Landmarks bgLm = faceShape(0.0);
    const Landmarks faceLm = faceShape(0.6);  // open mouth, also moves the jaw
    const cv::Mat bg = texturedBackground();
    const cv::Mat face = uniformFace(faceLm, {250, 10, 10});
    CompositorOptions o;
    o.feather = 4;
    o.region = kMouthNode;
    cv::Mat out, whole;
    const auto r = Compositor(o).compose(bg, bgLm, face, faceLm, out);
    EXPECT_TRUE(r.warped);
    Compositor().compose(bg, bgLm, face, faceLm, whole);

    const cv::Vec3b red(10, 10, 250);  // BGR of the face colour
    // The mouth centre is the face's; the eyes and brows are the footage's,
    // bit for bit with the warp limited to the region (points far from it).
    const cv::Point mouth = (at(r.shape, 62) + at(r.shape, 66)) / 2;
    EXPECT_EQ(out.at<cv::Vec3b>(mouth), red);
    for (int i : {19, 24, 37, 44}) {
        EXPECT_LE(cv::norm(cv::Vec3d(out.at<cv::Vec3b>(at(bgLm, i))) - cv::Vec3d(bg.at<cv::Vec3b>(at(bgLm, i))),
                           cv::NORM_INF), 1.0)
            << "landmark " << i;
        EXPECT_EQ(whole.at<cv::Vec3b>(at(bgLm, i)), red) << "the whole face covers landmark " << i;
    }
    // Feathered from the hull inwards: at the chin (jaw point 8) the weight is
    // below one, well inside it is one.
    const cv::Vec3b chin = out.at<cv::Vec3b>(at(r.shape, 8) + cv::Point(0, -1));
    EXPECT_LT(chin[2], 250);
    EXPECT_GT(chin[2], bg.at<cv::Vec3b>(at(r.shape, 8) + cv::Point(0, -1))[2]);
}

TEST(CompositorRegion, TextFormRoundTripsAndBadRegionsAreRefused)
{
    EXPECT_EQ(kMouthNode.size(), 20u + 5u + 9u);
    EXPECT_EQ(hf::render::regionText(kMouthNode), "48-67,31-35,4-12");
    EXPECT_EQ(hf::render::parseRegion("1 2,3"), (std::vector<int>{1, 2, 3}));
    EXPECT_TRUE(hf::render::parseRegion("").empty());
    EXPECT_TRUE(hf::render::parseRegion("face").empty());
    for (const char* bad : {"1,2", "48-70", "a-3", "5-2", "-1,2,3", "1,,2"})
        EXPECT_THROW(hf::render::parseRegion(bad), hf::InvalidArgument) << bad;
    try {
        hf::render::parseRegion("1,2,2");
        ADD_FAILURE() << "a repeat accepted";
    } catch (const hf::InvalidArgument& e) {
        EXPECT_NE(std::string(e.what()).find("twice"), std::string::npos) << e.what();
    }
    CompositorOptions o;
    o.region = {1, 2, 90};
    EXPECT_THROW(Compositor{o}, hf::InvalidArgument);
}
