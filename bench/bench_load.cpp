// Start-up cost of a speaker model (issue 12: model 2 load <= 1.5 s): the
// wall and CPU time of opening the file, SpeakerModel::load, building the
// Reconstructor and rendering the first frame, each printed on its own,
// with the process's resident memory after each step. CPU time shows the
// work when other jobs share the cores; wall time includes the page cache
// (run twice for a warm figure). Large tables are mapped and read on first
// use, so the first frame carries what loading no longer does.
//
// Every node is driven (the resynthesis path: each node's c analysed from
// footage), or with --mouth-only only the animated nodes (hierrecon driven
// by speech: model 2's face has no input); the last line says which texture
// bases the frames needed.
//
//   bench_load MODEL [--frames N] [--mouth-only]
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/render/reconstructor.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>

namespace {

// VmRSS of this process in MB (0 if unknown).
double residentMb()
{
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind("VmRSS:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
    return 0.0;
}

struct Clock {
    std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
    std::clock_t cpu = std::clock();
    void lap(const char* what)
    {
        const auto w = std::chrono::steady_clock::now();
        const std::clock_t c = std::clock();
        std::printf("%-28s wall %7.3f s  cpu %7.3f s  resident %7.1f MB\n", what,
                    std::chrono::duration<double>(w - wall).count(), double(c - cpu) / CLOCKS_PER_SEC, residentMb());
        wall = w;
        cpu = c;
    }
};

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_load MODEL [--frames N] [--mouth-only]\n");
        return 2;
    }
    int frames = 3;
    bool mouthOnly = false;
    for (int i = 2; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--mouth-only")) mouthOnly = true;
    }
    Clock total, step;
    const hf::io::ModelReader reader(argv[1]);
    step.lap("open");
    auto model = std::make_shared<const hf::model::SpeakerModel>(hf::model::SpeakerModel::load(reader));
    step.lap("SpeakerModel::load");
    hf::render::Reconstructor recon(model);
    step.lap("Reconstructor");
    std::vector<Eigen::VectorXd> params(model->nodes.size());
    hf::render::FaceRender face;
    for (int f = 0; f < frames; ++f) {
        for (size_t k = 0; k < params.size(); ++k)
            if (!mouthOnly || model->nodes[k].animated)
                params[k] = Eigen::VectorXd::Constant(model->nodes[k].appearance.modes(), 0.1 * (f + 1));
        recon.render(params, face);
        step.lap(f == 0 ? "first frame (every node)" : "next frame");
    }
    total.lap("total");
    std::printf("bases read:");
    for (const auto& n : model->nodes)
        std::printf(" %s grey %s, Y %s, I %s, Q %s;", n.name.c_str(), n.grey.basisFetched() ? "yes" : "no",
                    n.y.basisFetched() ? "yes" : "no", n.i.basisFetched() ? "yes" : "no", n.q.basisFetched() ? "yes" : "no");
    std::printf("\n");
    return 0;
}
