// A node in the model file: /nodes/<name>/{pdm, grey, appearance, y, i, q,
// lut} plus the mesh, the shape-free frame and the mode meanings
// (docs/file-formats.md).
#include "hierface/model/node_model.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

namespace hf::model {

void NodeModel::save(io::ModelWriter& w, const std::string& g) const
{
    w.setAttribute(g, "animated", static_cast<std::int64_t>(animated ? 1 : 0));
    w.setAttribute(g, "frame_width", static_cast<std::int64_t>(frameSize.width));
    w.setAttribute(g, "frame_height", static_cast<std::int64_t>(frameSize.height));
    w.setAttribute(g, "alpha_mean", alphaMean);
    w.setAttribute(g, "beta_mean", betaMean);
    w.writeIntVector(g + "/points", points);
    w.writeIntVector(g + "/anchors", anchors);
    std::vector<int> tri;
    for (const auto& t : triangles) tri.insert(tri.end(), t.begin(), t.end());
    w.writeIntVector(g + "/triangles", tri);
    w.writeMatrix(g + "/reference", reference);
    w.writeVector(g + "/grey_reference", greyReference, true);
    pdm.save(w, g + "/pdm");
    grey.save(w, g + "/grey");
    appearance.save(w, g + "/appearance");
    y.save(w, g + "/y");
    i.save(w, g + "/i");
    q.save(w, g + "/q");
    if (!lut.empty()) lut.save(w, g + "/lut");
    if (trainingParams().size()) w.writeMatrix(g + "/training_params", trainingParams().cast<double>(), true);
    if (!detail.empty()) detail.save(w, g + "/detail");
    w.resetGroup(g + "/meanings");
    for (const auto& m : meanings) {
        const std::string mg = g + "/meanings/" + featureName(m.feature);
        w.resetGroup(mg);
        w.setAttribute(mg, "mode", static_cast<std::int64_t>(m.mode));
        w.setAttribute(mg, "sign", static_cast<std::int64_t>(m.sign));
        w.setAttribute(mg, "correlation", m.correlation);
    }
}

NodeModel NodeModel::load(const io::ModelReader& r, const std::string& g)
{
    r.require(g);
    const auto bad = [&](const std::string& what) { return FormatError(withPath(r.path(), "node " + g + ": " + what + ".")); };
    NodeModel n;
    n.name = g.substr(g.find_last_of('/') + 1);
    n.animated = r.intAttribute(g, "animated") != 0;
    n.frameSize = cv::Size(static_cast<int>(r.intAttribute(g, "frame_width")),
                           static_cast<int>(r.intAttribute(g, "frame_height")));
    n.alphaMean = r.doubleAttribute(g, "alpha_mean");
    n.betaMean = r.doubleAttribute(g, "beta_mean");
    n.points = r.readIntVector(g + "/points");
    n.anchors = r.readIntVector(g + "/anchors");
    const std::vector<int> tri = r.readIntVector(g + "/triangles");
    if (tri.size() % 3 != 0 || tri.empty()) throw bad("the triangle list is empty or not a multiple of 3");
    const int np = static_cast<int>(n.points.size());
    for (size_t k = 0; k < tri.size(); k += 3) {
        for (int j = 0; j < 3; ++j)
            if (tri[k + j] < 0 || tri[k + j] >= np) throw bad("a triangle uses point " + std::to_string(tri[k + j]));
        n.triangles.push_back({tri[k], tri[k + 1], tri[k + 2]});
    }
    for (int p : n.points)
        if (p < 0 || p >= kExtendedPoints) throw bad("point index " + std::to_string(p) + " is out of range");
    n.reference = r.readMatrix(g + "/reference", np, 2);
    n.pdm = shape::Pdm::load(r, g + "/pdm");
    if (n.pdm.points() != np) throw bad("the PDM and the point list disagree");
    n.grey = TextureModel::load(r, g + "/grey");
    n.greyReference = r.readVector(g + "/grey_reference", n.grey.dims());
    n.appearance = AppearanceModel::load(r, g + "/appearance");
    if (n.appearance.shapeModes() != n.pdm.modes() || n.appearance.greyModes() != n.grey.modes())
        throw bad("the appearance model's shape/grey modes disagree with the PDM and grey-level model");
    n.y = TextureModel::load(r, g + "/y");
    n.i = TextureModel::load(r, g + "/i");
    n.q = TextureModel::load(r, g + "/q");
    if (n.y.dims() != n.grey.dims() || n.i.dims() != n.grey.dims() || n.q.dims() != n.grey.dims())
        throw bad("the Y, I, Q and grey-level models cover different pixel counts");
    // The colour table's Y, I, Q columns are checked against these models
    // when first used (a table of another shape is a FormatError then).
    if (r.has(g + "/lut")) n.lut = ColourLut::load(r, g + "/lut", n.y.modes(), n.i.modes(), n.q.modes());
    n.deriveYOfGrey();
    if (r.has(g + "/training_params"))
        n.trainingParamsTable = io::LazyTable<float>(r, g + "/training_params", n.lut.empty() ? -1 : n.lut.rows(),
                                                     n.appearance.modes());
    if (r.has(g + "/detail")) {
        if (!r.has(g + "/training_params")) throw bad("it has a detail layer but no training parameters to key it");
        // The layer's keys are rows of the training parameters: mapped, only
        // those rows are read.
        n.detail = DetailLayer::load(r, g + "/detail", n.trainingParams(), n.appearance.standardDeviations(), n.grey.dims());
    }
    if (r.has(g + "/meanings"))
        for (const std::string& f : r.children(g + "/meanings")) {
            const std::string mg = g + "/meanings/" + f;
            ModeMeaning m;
            try {
                m.feature = parseFeature(f);
            } catch (const InvalidArgument& e) {
                throw bad(e.what());
            }
            m.mode = static_cast<int>(r.intAttribute(mg, "mode"));
            m.sign = static_cast<int>(r.intAttribute(mg, "sign"));
            m.correlation = r.doubleAttribute(mg, "correlation");
            if (m.mode < 0 || m.mode >= n.appearance.modes() || (m.sign != 1 && m.sign != -1))
                throw bad("mode meaning " + f + " names mode " + std::to_string(m.mode) + " sign " + std::to_string(m.sign));
            n.meanings.push_back(m);
        }
    try {
        n.prepareWarp();
    } catch (const InvalidArgument& e) {
        throw bad(std::string("its mesh is unusable: ") + e.what());
    }
    if (n.pixels() != n.grey.dims()) throw bad("the mesh covers " + std::to_string(n.pixels()) +
                                               " pixels, the texture models " + std::to_string(n.grey.dims()));
    return n;
}

}  // namespace hf::model
