// Model figures on a corpus (issue 4 targets): load time, and the
// reconstruction of frames from their own appearance parameters — per node,
// shape RMS (px, against the landmarks) and luminance RMS (0..255, in the
// node's shape-free frame), also as a fraction of the pixels' s.d. about
// their mean over the frames.
//
//   bench_model MODEL CORPUS_DIR LANDMARK_DIR IDLIST [--node mouth] [--every K] [--resave OUT]
// (--resave with IDLIST "-" only rewrites the model and times its loading)
// Luminance is de-normalised with the frame's own α, β (analysis output)
// and, second figure, with the α, β of the colour-LUT row the renderer
// would pick.
#include "hierface/core/corpus.hpp"
#include "hierface/core/landmark_file.hpp"
#include "hierface/gst/media_reader.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

int main(int argc, char** argv)
{
    if (argc < 5) {
        std::fprintf(stderr, "usage: bench_model MODEL CORPUS_DIR LANDMARK_DIR IDLIST [--node N] [--every K]\n");
        return 2;
    }
    std::string nodeName = "mouth", resave;
    int every = 1;
    for (int a = 5; a + 1 < argc; a += 2) {
        if (!std::strcmp(argv[a], "--node")) nodeName = argv[a + 1];
        if (!std::strcmp(argv[a], "--every")) every = std::atoi(argv[a + 1]);
        if (!std::strcmp(argv[a], "--resave")) resave = argv[a + 1];
    }
    try {
        const auto t0 = std::chrono::steady_clock::now();
        const hf::model::SpeakerModel m = hf::model::SpeakerModel::load(argv[1]);
        const double loadS = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("model %s: %.1f MB, loaded in %.2f s\n", argv[1], std::filesystem::file_size(argv[1]) / 1e6, loadS);
        if (!resave.empty()) {
            // Rewrites the model with this build's writer (file size and load
            // time of the current storage choices), then times loading it.
            hf::io::ModelWriter w = hf::io::ModelWriter::create(resave);
            m.save(w);
            w.commit();
            const auto t1 = std::chrono::steady_clock::now();
            const hf::model::SpeakerModel again = hf::model::SpeakerModel::load(resave);
            std::printf("rewritten as %s: %.1f MB, loaded in %.2f s\n", resave.c_str(),
                        std::filesystem::file_size(resave) / 1e6,
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count());
            if (argv[4] == std::string("-")) return 0;
        }
        const hf::model::NodeModel& node = m.node(nodeName);
        const auto clips = hf::findClips(argv[2], argv[4]);
        double shapeSq = 0, lumSq = 0, lutSq = 0;
        long shapeN = 0, lumN = 0, frames = 0, failed = 0;
        Eigen::VectorXd sum = Eigen::VectorXd::Zero(node.pixels()), sumSq = Eigen::VectorXd::Zero(node.pixels());
        for (const auto& c : clips) {
            const hf::LandmarkTrack t = hf::readLandmarkFile(std::string(argv[3]) + "/" + c.id + ".landmarks");
            hf::gst::VideoReader r(c.videoPath);
            cv::Mat bgr;
            double pts;
            for (size_t k = 0; r.next(bgr, pts) && k < t.frames.size(); ++k) {
                if (k % every || !t.frames[k].hasFace()) continue;
                try {
                    const hf::shape::Shape2d ext = hf::model::extendedShape(t.frames[k].points);
                    const hf::model::NodeAnalysis a = node.analyse(bgr, ext, m.sampling);
                    const hf::model::NodeSynthesis s = node.synthesise(a.c);
                    const hf::shape::Shape2d truth = hf::model::selectPoints(ext, node.points);
                    shapeSq += (a.pose.apply(s.shape) - truth).squaredNorm();
                    shapeN += truth.size();
                    lumSq += (node.denormalise(s.grey, a.alpha, a.beta) - a.y).squaredNorm();
                    const Eigen::VectorXf lum0 = node.denormalise(s.grey, node.alphaMean, node.betaMean);
                    const int row = node.lut.nearest(node.y.project(lum0));
                    lutSq += (node.denormalise(s.grey, node.lut.alpha()(row), node.lut.beta()(row)) - a.y).squaredNorm();
                    lumN += a.y.size();
                    sum += a.y.cast<double>();
                    sumSq += a.y.cast<double>().cwiseAbs2();
                    ++frames;
                } catch (const std::exception&) {
                    ++failed;
                }
            }
        }
        if (!frames) throw std::runtime_error("no frame could be analysed");
        const Eigen::VectorXd var = sumSq / frames - (sum / frames).cwiseAbs2();
        const double pixelSd = std::sqrt(var.cwiseMax(0.0).mean());
        const double lumRms = std::sqrt(lumSq / lumN);
        std::printf("%s on %zu clips (%ld frames, %ld failed): shape RMS %.3f px; luminance RMS %.2f (own alpha/beta) = %.3f of "
                    "the pixel s.d. %.2f; %.2f with the LUT row's alpha/beta\n",
                    nodeName.c_str(), clips.size(), frames, failed, std::sqrt(shapeSq / shapeN), lumRms, lumRms / pixelSd,
                    pixelSd, std::sqrt(lutSq / lumN));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_model: %s\n", e.what());
        return 1;
    }
    return 0;
}
