#include "region_model.hpp"

#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/stats/kmeans.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hf::track::detail {

namespace {

shape::Shape2d regionShape(const Landmarks& all, const std::vector<int>& indices)
{
    shape::Shape2d s(static_cast<Eigen::Index>(indices.size()), 2);
    for (size_t i = 0; i < indices.size(); ++i) s.row(static_cast<Eigen::Index>(i)) = all.row(indices[i]);
    return s;
}

double percentile(const Eigen::VectorXd& ascending, double q)
{
    if (ascending.size() == 0) return 0.0;
    const double pos = q * static_cast<double>(ascending.size() - 1);
    const Eigen::Index lo = static_cast<Eigen::Index>(std::floor(pos));
    const Eigen::Index hi = std::min<Eigen::Index>(lo + 1, ascending.size() - 1);
    const double f = pos - static_cast<double>(lo);
    return (1.0 - f) * ascending(lo) + f * ascending(hi);
}

// Residuals of held-out frames at their true landmarks under profile models
// built without them: what E looks like on a frame the model has not seen
// when the landmarks are right.
Eigen::VectorXd crossValidatedResiduals(const Eigen::MatrixXf& profiles, double energy)
{
    const Eigen::Index n = profiles.cols(), d = profiles.rows();
    const int folds = static_cast<int>(std::min<Eigen::Index>(5, n));
    Eigen::VectorXd res(n);
    stats::PcaOptions po;
    po.energy = energy;
    Eigen::VectorXf dv(d), bv, p(d);
    for (int f = 0; f < folds; ++f) {
        Eigen::Index trainCount = 0;
        for (Eigen::Index i = 0; i < n; ++i) trainCount += (i % folds != f);
        Eigen::MatrixXd train(d, trainCount);
        for (Eigen::Index i = 0, c = 0; i < n; ++i)
            if (i % folds != f) train.col(c++) = profiles.col(i).cast<double>();
        const stats::PcaModel m = stats::fitPca(train, po);
        const Eigen::MatrixXf basis = m.basis().cast<float>();
        const Eigen::VectorXf mean = m.mean().cast<float>();
        bv.resize(basis.cols());
        for (Eigen::Index i = f; i < n; i += folds) {
            p = profiles.col(i);
            res(i) = profileResidual(p, mean, basis, dv, bv);
        }
    }
    std::sort(res.data(), res.data() + res.size());
    return res;
}

}  // namespace

void RegionModel::derive()
{
    profileBasis = profile.basis().cast<float>();
    profileMean = profile.mean().cast<float>();
    const shape::Shape2d mean = pdm.meanShape();
    const Eigen::Vector2d c = shape::centroid(mean);
    radius = std::max(1.0, std::sqrt((mean.rowwise() - c.transpose()).squaredNorm() / static_cast<double>(mean.rows())));
    modeUnit = std::sqrt(static_cast<double>(pdm.points()));
    residual95 = std::max(1e-9, percentile(trainingResiduals, 0.95));
}

double RegionModel::confidence(double error) const
{
    if (!std::isfinite(error)) return 0.0;
    // Log scale: a lost region's residual (noise, wrong place) is 2-3 orders
    // of magnitude above the training residuals, while a new clip's lighting
    // alone can double it.
    constexpr double kLostRatio = 100.0;
    if (error <= residual95) return 1.0;
    return std::max(0.0, 1.0 - std::log(error / residual95) / std::log(kLostRatio));
}

RegionModel trainRegion(const std::string& name, const std::vector<ProfileFrame>& frames,
                        const std::vector<Landmarks>& shapes, const DsmOptions& options)
{
    RegionModel m;
    m.name = name;
    m.indices = regionIndices(name);
    const int n = static_cast<int>(m.indices.size());
    const int count = static_cast<int>(shapes.size());

    std::vector<shape::Shape2d> regionShapes;
    regionShapes.reserve(shapes.size());
    for (const Landmarks& s : shapes) regionShapes.push_back(regionShape(s, m.indices));
    shape::PdmOptions po;
    po.energy = options.shapeEnergy;
    po.minPointSd = options.minModeSd;
    m.pdm = shape::Pdm::train(regionShapes, po);

    if (options.starts > 0) {
        Eigen::MatrixXd b(m.pdm.modes(), count);
        for (int i = 0; i < count; ++i) b.col(i) = m.pdm.fit(regionShapes[static_cast<size_t>(i)]).b;
        stats::KMeansOptions ko;
        ko.k = std::min(options.starts, count);
        ko.seed = options.seed;
        m.starts = stats::kmeans(b, ko).centres;
    } else {
        m.starts.resize(m.pdm.modes(), 0);
    }

    const int r = options.patchSize;
    const Eigen::Index dims = static_cast<Eigen::Index>(n) * r * r;
    Eigen::MatrixXf profiles(dims, count);
    Eigen::VectorXd xy(2 * n);
    for (int i = 0; i < count; ++i) {
        for (int j = 0; j < n; ++j) {
            xy(2 * j) = shapes[static_cast<size_t>(i)](m.indices[static_cast<size_t>(j)], 0);
            xy(2 * j + 1) = shapes[static_cast<size_t>(i)](m.indices[static_cast<size_t>(j)], 1);
        }
        if (!frames[static_cast<size_t>(i)].sample(xy.data(), n, profiles.col(i).data()))
            throw DataError("DSM training: the " + name + " landmarks of training frame " + std::to_string(i) +
                            " leave the frame (or are not finite).");
        if (options.normaliseProfiles) normaliseProfile(profiles.col(i));
    }
    stats::PcaOptions pp;
    pp.energy = options.profileEnergy;
    m.profile = stats::fitPca(profiles.cast<double>(), pp);
    m.trainingResiduals = crossValidatedResiduals(profiles, options.profileEnergy);
    m.derive();
    return m;
}

void saveRegion(const RegionModel& region, io::ModelWriter& writer, const std::string& group)
{
    writer.writeIntVector(group + "/indices", region.indices);
    region.pdm.save(writer, group + "/shape");
    // The search runs in float, so float32 on disk loses nothing it uses.
    writer.writeVector(group + "/profile/mean", region.profile.mean(), true);
    writer.writeMatrix(group + "/profile/basis", region.profile.basis(), true);
    writer.writeVector(group + "/profile/eigenvalues", region.profile.eigenvalues());
    writer.setAttribute(group + "/profile", "total_variance", region.profile.totalVariance());
    writer.setAttribute(group + "/profile", "count", static_cast<std::int64_t>(region.profile.count()));
    writer.writeMatrix(group + "/starts", region.starts);
    writer.writeVector(group + "/training_residuals", region.trainingResiduals);
}

RegionModel loadRegion(const io::ModelReader& reader, const std::string& group, const std::string& name,
                       int patchSize)
{
    const auto bad = [&](const std::string& what) {
        return FormatError(withPath(reader.path(), "tracker region " + name + ": " + what + "."));
    };
    reader.require(group);
    RegionModel m;
    m.name = name;
    m.indices = reader.readIntVector(group + "/indices");
    std::vector<int> expected;
    try {
        expected = regionIndices(name);
    } catch (const InvalidArgument&) {
        throw bad("unknown region name");
    }
    if (m.indices != expected) throw bad("the stored landmark indices do not match the region");
    const int n = static_cast<int>(m.indices.size());
    m.pdm = shape::Pdm::load(reader, group + "/shape");
    if (m.pdm.points() != n)
        throw bad("the shape model has " + std::to_string(m.pdm.points()) + " points, the region " + std::to_string(n));
    const int dims = n * patchSize * patchSize;
    const Eigen::VectorXd ev = reader.readVector(group + "/profile/eigenvalues");
    const Eigen::VectorXd mean = reader.readVector(group + "/profile/mean", dims);
    const Eigen::MatrixXd basis = reader.readMatrix(group + "/profile/basis", dims, static_cast<int>(ev.size()));
    try {
        m.profile = stats::PcaModel(mean, basis, ev, reader.doubleAttribute(group + "/profile", "total_variance"),
                                    reader.intAttribute(group + "/profile", "count"));
    } catch (const InvalidArgument& e) {
        throw bad(std::string("bad profile model: ") + e.what());
    }
    m.starts = reader.readMatrix(group + "/starts", m.pdm.modes(), -1);
    m.trainingResiduals = reader.readVector(group + "/training_residuals");
    if (m.trainingResiduals.size() < 1 || !m.trainingResiduals.allFinite()) throw bad("no training residuals");
    if (!m.starts.allFinite()) throw bad("non-finite start shapes");
    m.derive();
    return m;
}

}  // namespace hf::track::detail
