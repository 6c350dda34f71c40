// Background-addition benchmark: hf::render::Compositor::compose on a
// 360x288 BGR synthetic-speaker frame (head turned 3°, mouth closed) with a
// synthetic face (mouth open, brows raised, RGBA with the forehead-extended
// hull as alpha). Target: >= 200 frames/s on one core for the whole compose.
//
// Run from a release build pinned to one core:
//   taskset -c 0 build-release/bench/bench_compose [iterations]
#include "hierface/render/compositor.hpp"
#include "hierface/synthetic/face_model.hpp"
#include "hierface/synthetic/face_renderer.hpp"
#include "hierface/texture/forehead.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct Timing {
    double wallMs, cpuMs;  // per call; CPU time is what counts on a shared, loaded machine
};

template <typename F>
Timing msPerCall(int iterations, F&& f)
{
    f();  // first frame: triangulation, scratch buffers
    const auto t0 = Clock::now();
    const std::clock_t c0 = std::clock();
    for (int i = 0; i < iterations; ++i) f();
    const double cpu = 1000.0 * double(std::clock() - c0) / CLOCKS_PER_SEC;
    return {std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / iterations, cpu / iterations};
}

cv::Mat faceRgba(const cv::Mat& bgr, const hf::Landmarks& shape)
{
    cv::Mat rgba;
    cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
    const auto ext = hf::texture::withVirtualForehead(shape);
    std::vector<cv::Point> pts, hull;
    for (int i = 0; i < ext.rows(); ++i) pts.emplace_back(int(ext(i, 0)), int(ext(i, 1)));
    cv::convexHull(pts, hull);
    cv::Mat alpha(bgr.size(), CV_8UC1, cv::Scalar(0));
    cv::fillConvexPoly(alpha, hull, cv::Scalar(255));
    cv::insertChannel(alpha, rgba, 3);
    return rgba;
}

}  // namespace

int main(int argc, char** argv)
{
    const int iterations = argc > 1 ? std::atoi(argv[1]) : 2000;
    cv::setNumThreads(1);

    const hf::synthetic::FaceModel model;
    hf::synthetic::FaceRenderer renderer(model, 7);
    hf::synthetic::FaceParams bgParams;
    bgParams.pose.rotDeg = 3.0;
    bgParams.pose.tx = 5.0;
    const hf::Landmarks bgLm = model.shape(bgParams);
    const cv::Mat bg = renderer.render(bgLm, bgParams.pose, {}, 1);

    hf::synthetic::FaceParams faceParams;
    faceParams.open = 0.7;
    faceParams.browRaise[0] = faceParams.browRaise[1] = 0.6;
    const hf::Landmarks faceLm = model.shape(faceParams);
    const cv::Mat face = faceRgba(renderer.render(faceLm, faceParams.pose, {}, 2), faceLm);

    cv::Mat out;
    std::printf("compose 360x288 BGR, face 360x288 RGBA, %d calls each:\n", iterations);
    struct Case {
        const char* name;
        bool warp;
        int feather;
        hf::shape::Interpolation paste;
    };
    constexpr auto kCubic = hf::shape::Interpolation::Cubic, kBilinear = hf::shape::Interpolation::Bilinear;
    for (const Case& c : {Case{"warp + feather 10 (defaults)", true, 10, kCubic},
                          Case{"the same, bilinear paste", true, 10, kBilinear}, Case{"no warp, feather 10", false, 10, kCubic},
                          Case{"warp, hard edge", true, 0, kCubic}}) {
        hf::render::CompositorOptions o;
        o.warpBackground = c.warp;
        o.feather = c.feather;
        o.interpolation = c.paste;
        hf::render::Compositor compositor(o);
        hf::render::ComposeResult r;
        const Timing t = msPerCall(iterations, [&] { r = compositor.compose(bg, bgLm, face, faceLm, out); });
        std::printf("  %-30s CPU %.3f ms/frame = %.0f frames/s (wall %.3f ms; warped %d, folded %lld, touched %dx%d)\n",
                    c.name, t.cpuMs, 1000.0 / t.cpuMs, t.wallMs, int(r.warped),
                    static_cast<long long>(compositor.foldedFrames()), r.touched.width, r.touched.height);
    }
    return 0;
}
