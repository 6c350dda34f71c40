// Piecewise-affine warp benchmark: sample() and render() of a 360x288 BGR
// frame with the iBUG-68 synthetic mean shape (lips parted slightly so the
// inner-lip points are distinct), target = mean under a small similarity.
//
// Run from a release build pinned to one core:
//   taskset -c 0 build-release/bench/bench_warp [iterations]
#include "hierface/shape/piecewise_affine.hpp"
#include "hierface/shape/triangulation.hpp"
#include "hierface/synthetic/face_model.hpp"

#include <opencv2/core.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace {

using Clock = std::chrono::steady_clock;

template <typename F>
double msPerCall(int iterations, F&& f)
{
    f();  // warm caches and allocate outputs once
    const auto t0 = Clock::now();
    for (int i = 0; i < iterations; ++i) f();
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count() / iterations;
}

}  // namespace

int main(int argc, char** argv)
{
    const int iterations = argc > 1 ? std::atoi(argv[1]) : 500;
    cv::setNumThreads(1);

    const hf::synthetic::FaceModel model;
    hf::synthetic::FaceParams params;
    params.open = 0.1;
    const hf::shape::Shape2d mean = model.deform(params);

    const auto t0 = Clock::now();
    const hf::shape::ReferenceFrame ref = hf::shape::fitReferenceFrame(mean, 2);
    const hf::shape::Triangulation tri = hf::shape::delaunay(ref.shape);
    const hf::shape::PiecewiseAffineWarp warp(ref.shape, tri, ref.size);
    const double buildMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

    hf::shape::Similarity sim;
    sim.scale = 1.05;
    sim.rotation = 0.08;
    sim.translation << -6.0, 4.0;
    const hf::shape::Shape2d target = sim.apply(mean);

    cv::Mat frame(288, 360, CV_8UC3);
    cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(256));
    cv::Mat patch, out = frame.clone();

    const double sampleMs = msPerCall(iterations, [&] { warp.sample(frame, target, patch); });
    const double renderMs = msPerCall(iterations, [&] { warp.render(patch, target, out); });

    std::printf("mesh: %zu triangles, reference frame %dx%d, %d mask pixels; build %.2f ms\n", tri.size(),
                ref.size.width, ref.size.height, warp.pixelCount(), buildMs);
    std::printf("sample 360x288 CV_8UC3: %.3f ms/call (%d calls)\n", sampleMs, iterations);
    std::printf("render 360x288 CV_8UC3: %.3f ms/call (%d calls)\n", renderMs, iterations);
    return 0;
}
