// Start-up cost of a speaker model (issue 12: model 2 load <= 1.5 s): the
// wall and CPU time of opening the file, SpeakerModel::load, building the
// Reconstructor and rendering the first frame, each printed on its own.
// CPU time shows the work when other jobs share the cores; wall time
// includes the page cache (run twice for a warm figure).
//
//   bench_load MODEL [--frames N]
#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"
#include "hierface/render/reconstructor.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>

namespace {

struct Clock {
    std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
    std::clock_t cpu = std::clock();
    void lap(const char* what)
    {
        const auto w = std::chrono::steady_clock::now();
        const std::clock_t c = std::clock();
        std::printf("%-28s wall %7.3f s  cpu %7.3f s\n", what, std::chrono::duration<double>(w - wall).count(),
                    double(c - cpu) / CLOCKS_PER_SEC);
        wall = w;
        cpu = c;
    }
};

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_load MODEL [--frames N]\n");
        return 2;
    }
    int frames = 3;
    for (int i = 2; i + 1 < argc; ++i)
        if (!std::strcmp(argv[i], "--frames")) frames = std::atoi(argv[i + 1]);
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
            params[k] = Eigen::VectorXd::Constant(model->nodes[k].appearance.modes(), 0.1 * (f + 1));
        recon.render(params, face);
        step.lap(f == 0 ? "first frame (every node)" : "next frame");
    }
    total.lap("total");
    return 0;
}
