// `hierface inspect MODEL`: what a model file holds, for people.
#include "cli.hpp"
#include "commands.hpp"

#include "hierface/io/model_file.hpp"
#include "hierface/model/speaker_model.hpp"

#include <cstdio>
#include <filesystem>

namespace hf::cli {

namespace {

// Any PCA-like model (stats::PcaModel, model::TextureModel).
template <typename Pca>
void printPca(const char* what, const Pca& m)
{
    std::printf("    %-11s %4d modes of %6d dims, %5.1f %% of the variance\n", what, m.modes(), m.dims(),
                100.0 * m.keptEnergy());
}

std::string pointList(const std::vector<int>& pts)
{
    // Runs as "17-21", like the layout files.
    std::string s;
    for (size_t k = 0; k < pts.size();) {
        size_t e = k;
        while (e + 1 < pts.size() && pts[e + 1] == pts[e] + 1) ++e;
        s += (s.empty() ? "" : " ") + std::to_string(pts[k]) + (e > k ? "-" + std::to_string(pts[e]) : "");
        k = e + 1;
    }
    return s;
}

}  // namespace

int runInspect(int argc, char** argv)
{
    std::string path;
    Parser p("inspect", "MODEL", "Prints a model file's layout, model dimensions and energies, training corpus and groups.");
    p.app.add_option("MODEL", path)->required();
    if (!p.parse(argc, argv)) return 0;
    const io::ModelReader r(path);
    std::printf("model %s\n  id %s, container format %d, %.1f MB\n", path.c_str(), r.modelId().c_str(), r.formatVersion(),
                std::filesystem::file_size(path) / 1e6);
    std::printf("  groups:");
    for (const auto& g : r.children("/")) std::printf(" /%s", g.c_str());
    std::printf("\n");
    if (!r.has("/nodes")) {
        std::printf("  no appearance part (/nodes): run `hierface build` to add it\n");
        return 0;
    }
    const model::SpeakerModel m = model::SpeakerModel::load(r);
    const auto& c = m.corpus;
    std::printf("corpus: %zu clips, %lld frames used, %lld skipped, %dx%d at %.2f fps\n", c.clipIds.size(),
                static_cast<long long>(c.framesUsed), static_cast<long long>(c.framesSkipped), c.width, c.height, c.fps);
    std::printf("layout %s, energy %.3f per model\n", m.layout.source.c_str(), m.energy);
    for (const auto& n : m.nodes) {
        std::printf("  node %s%s%s\n", n.name.c_str(),
                    n.parent >= 0 ? (" (child of " + m.nodes[static_cast<size_t>(n.parent)].name + ")").c_str() : " (root)",
                    n.animated ? "" : ", animated through its children");
        std::printf("    points      %s%s\n", pointList(n.points).c_str(),
                    n.anchors.empty() ? "" : ("; anchors " + pointList(n.anchors)).c_str());
        std::printf("    texture     %d pixels in a %dx%d frame, %zu triangles\n", n.pixels(), n.frameSize.width,
                    n.frameSize.height, n.triangles.size());
        printPca("pdm", n.pdm.pca());
        printPca("grey", n.grey);
        std::printf("    %-11s %4d modes (%d shape + %d grey), W_s %.4g, %5.1f %% of the variance\n", "appearance",
                    n.appearance.modes(), n.appearance.shapeModes(), n.appearance.greyModes(), n.appearance.weight(),
                    100.0 * n.appearance.combined().keptEnergy());
        printPca("Y", n.y);
        printPca("I", n.i);
        printPca("Q", n.q);
        std::printf("    colour LUT  %d rows; photometric mean alpha %.2f, beta %.2f\n", n.lut.rows(), n.alphaMean, n.betaMean);
        for (const auto& mm : n.meanings)
            std::printf("    meaning     %s = mode %d, sign %+d (r = %.2f)\n", model::featureName(mm.feature), mm.mode,
                        mm.sign, mm.correlation);
    }
    return 0;
}

}  // namespace hf::cli
