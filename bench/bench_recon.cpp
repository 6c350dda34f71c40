// Reconstruction speed (issue 5 target: hierrecon ≥ 100 fps with model 2,
// ≥ 40 fps with model 1, one core, 360×288 footage): renders N frames whose
// animated nodes take training parameters (rows of trainingParams, cycled).
//   taskset -c 0 bench_recon MODEL [N] [--no-parent] [--parent-detail SIGMA] [--no-detail]
#include "hierface/render/reconstructor.hpp"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace {

double cpuSeconds()
{
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc < 2) {
        std::fprintf(stderr, "usage: bench_recon MODEL [N] [--no-parent] [--parent-detail SIGMA] [--no-detail]\n");
        return 2;
    }
    const int n = argc > 2 && argv[2][0] != '-' ? std::atoi(argv[2]) : 300;
    hf::render::ReconstructOptions o;
    for (int a = 2; a < argc; ++a) {
        if (!std::strcmp(argv[a], "--no-parent")) o.parentApproximation = false;
        if (!std::strcmp(argv[a], "--no-detail")) o.detail = false;
        if (!std::strcmp(argv[a], "--parent-detail") && a + 1 < argc) o.parentDetailSigma = std::atof(argv[++a]);
    }
    try {
        auto model = std::make_shared<const hf::model::SpeakerModel>(hf::model::SpeakerModel::load(argv[1]));
        hf::render::Reconstructor r(model, o);
        std::vector<Eigen::VectorXd> params(model->nodes.size());
        hf::render::FaceRender out;
        r.render(params, out);  // warm-up
        const double c0 = cpuSeconds();
        const auto w0 = std::chrono::steady_clock::now();
        for (int k = 0; k < n; ++k) {
            for (size_t j = 0; j < params.size(); ++j) {
                const auto& node = model->nodes[j];
                if (!node.animated || node.trainingParams().rows() == 0) continue;
                params[j] = node.trainingParams().row((k * 7) % node.trainingParams().rows()).transpose().cast<double>();
            }
            r.render(params, out);
        }
        const double cpu = cpuSeconds() - c0;
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        std::printf("%s: %d frames, canvas %dx%d, parent approximation %s (detail sigma %g), detail layers %s: "
                    "%.2f ms CPU/frame (%.0f fps), wall %.2f ms\n",
                    argv[1], n, r.canvasSize().width, r.canvasSize().height, o.parentApproximation ? "on" : "off",
                    o.parentDetailSigma, o.detail ? "on" : "off", 1e3 * cpu / n, n / cpu, 1e3 * wall / n);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_recon: %s\n", e.what());
        return 1;
    }
    return 0;
}
