// DsmOptions validation and the DsmModel: training and the /tracker group.
#include "hierface/core/error.hpp"
#include "hierface/core/text.hpp"
#include "hierface/io/model_file.hpp"
#include "hierface/track/dsm_tracker.hpp"

#include "profile_model.hpp"
#include "region_model.hpp"

#include <cmath>
#include <set>
#include <string>

namespace hf::track {

namespace {

constexpr std::int64_t kTrackerFormatVersion = 1;
constexpr int kMinTrainingFrames = 5;

std::string joinRegions(const std::vector<std::string>& r)
{
    std::string s;
    for (size_t i = 0; i < r.size(); ++i) s += (i ? "," : "") + r[i];
    return s;
}

}  // namespace

void DsmOptions::validate() const
{
    const auto fail = [](const std::string& m) { throw InvalidArgument("DSM option " + m); };
    if (patchSize < 3 || patchSize > 101 || patchSize % 2 == 0)
        fail("patchSize must be odd and in 3..101, got " + std::to_string(patchSize) + ".");
    if (starts < 0 || starts > 64) fail("starts must be in 0..64, got " + std::to_string(starts) + ".");
    if (maxIterations < 1) fail("maxIterations must be >= 1, got " + std::to_string(maxIterations) + ".");
    if (!(shapeEnergy > 0.0 && shapeEnergy <= 1.0))
        fail("shapeEnergy must be in (0, 1], got " + std::to_string(shapeEnergy) + ".");
    if (!(profileEnergy > 0.0 && profileEnergy <= 1.0))
        fail("profileEnergy must be in (0, 1], got " + std::to_string(profileEnergy) + ".");
    if (!(smoothing >= 0.0 && smoothing <= 10.0))
        fail("smoothing must be in [0, 10] px, got " + std::to_string(smoothing) + ".");
    if (!(initialStep > 0.0 && initialStep <= 50.0))
        fail("initialStep must be in (0, 50] px, got " + std::to_string(initialStep) + ".");
    if (!(minModeSd >= 0.0 && minModeSd <= 10.0))
        fail("minModeSd must be in [0, 10] px, got " + std::to_string(minModeSd) + ".");
    if (!(tolerance > 0.0 && tolerance <= 5.0))
        fail("tolerance must be in (0, 5] px, got " + std::to_string(tolerance) + ".");
    if (regions.empty()) fail("regions must name at least one region.");
    std::set<std::string> seen;
    std::vector<bool> covered(kNumLandmarks, false);
    for (const std::string& r : regions) {
        if (!seen.insert(r).second) fail("regions lists '" + r + "' twice.");
        std::vector<int> idx;
        try {
            idx = regionIndices(r);
        } catch (const InvalidArgument& e) {
            fail(std::string("regions: ") + e.what());
        }
        for (int i : idx) covered[static_cast<size_t>(i)] = true;
    }
    for (int i = 0; i < kNumLandmarks; ++i)
        if (!covered[static_cast<size_t>(i)])
            fail("regions must cover all 68 points; point " + std::to_string(i) + " is in none.");
}

DsmModel::DsmModel() = default;
DsmModel::~DsmModel() = default;
DsmModel::DsmModel(const DsmModel&) = default;
DsmModel& DsmModel::operator=(const DsmModel&) = default;
DsmModel::DsmModel(DsmModel&&) noexcept = default;
DsmModel& DsmModel::operator=(DsmModel&&) noexcept = default;

const DsmModel::Data& DsmModel::data() const
{
    if (!data_) throw InvalidArgument("the DSM model is empty (neither trained nor loaded).");
    return *data_;
}

bool DsmModel::empty() const
{
    return !data_;
}

const DsmOptions& DsmModel::options() const
{
    return data().options;
}

int DsmModel::trainingFrames() const
{
    return data().frames;
}

std::vector<DsmRegionInfo> DsmModel::regionInfo() const
{
    std::vector<DsmRegionInfo> out;
    for (const detail::RegionModel& r : data().regions) {
        DsmRegionInfo i;
        i.name = r.name;
        i.points = r.pdm.points();
        i.shapeModes = r.pdm.modes();
        i.profileModes = r.profile.modes();
        i.profileDims = r.profile.dims();
        i.starts = static_cast<int>(r.starts.cols());
        i.residual95 = r.residual95;
        out.push_back(i);
    }
    return out;
}

DsmModel DsmModel::train(const std::vector<cv::Mat>& grayFrames, const std::vector<Landmarks>& shapes,
                         const DsmOptions& options)
{
    options.validate();
    if (grayFrames.size() != shapes.size())
        throw InvalidArgument("DSM training: " + std::to_string(grayFrames.size()) + " frames but " +
                              std::to_string(shapes.size()) + " landmark shapes.");
    if (grayFrames.size() < static_cast<size_t>(kMinTrainingFrames))
        throw DataError("DSM training needs at least " + std::to_string(kMinTrainingFrames) +
                        " labelled frames, got " + std::to_string(grayFrames.size()) + ".");
    const cv::Size size = grayFrames[0].size();
    std::vector<detail::ProfileFrame> frames(grayFrames.size());
    for (size_t i = 0; i < grayFrames.size(); ++i) {
        const cv::Mat& g = grayFrames[i];
        if (g.type() != CV_8UC1 || g.size() != size)
            throw InvalidArgument("DSM training: frame " + std::to_string(i) +
                                  " is not 8-bit grey of the first frame's size.");
        if (!shapes[i].allFinite())
            throw DataError("DSM training: the landmarks of frame " + std::to_string(i) + " are not finite.");
        frames[i].prepare(g, options.smoothing, options.patchSize / 2);
    }
    auto data = std::make_shared<Data>();
    data->options = options;
    data->frames = static_cast<int>(grayFrames.size());
    data->width = size.width;
    data->height = size.height;
    for (const std::string& r : options.regions) data->regions.push_back(detail::trainRegion(r, frames, shapes, options));
    DsmModel m;
    m.data_ = std::move(data);
    return m;
}

void DsmModel::save(io::ModelWriter& writer) const
{
    const Data& d = data();
    const std::string g = "/tracker";
    writer.resetGroup(g);
    const DsmOptions& o = d.options;
    writer.setAttribute(g, "method", std::string("dsm"));
    writer.setAttribute(g, "format_version", kTrackerFormatVersion);
    writer.setAttribute(g, "patch_size", static_cast<std::int64_t>(o.patchSize));
    writer.setAttribute(g, "starts", static_cast<std::int64_t>(o.starts));
    writer.setAttribute(g, "max_iterations", static_cast<std::int64_t>(o.maxIterations));
    writer.setAttribute(g, "shape_energy", o.shapeEnergy);
    writer.setAttribute(g, "profile_energy", o.profileEnergy);
    writer.setAttribute(g, "smoothing", o.smoothing);
    writer.setAttribute(g, "normalise_profiles", static_cast<std::int64_t>(o.normaliseProfiles ? 1 : 0));
    writer.setAttribute(g, "initial_step", o.initialStep);
    writer.setAttribute(g, "tolerance", o.tolerance);
    writer.setAttribute(g, "min_mode_sd", o.minModeSd);
    // As a string: the attribute API has no unsigned 64-bit type.
    writer.setAttribute(g, "seed", std::to_string(o.seed));
    writer.setAttribute(g, "regions", joinRegions(o.regions));
    writer.setAttribute(g, "training_frames", static_cast<std::int64_t>(d.frames));
    writer.setAttribute(g, "frame_width", static_cast<std::int64_t>(d.width));
    writer.setAttribute(g, "frame_height", static_cast<std::int64_t>(d.height));
    for (const detail::RegionModel& r : d.regions) detail::saveRegion(r, writer, g + "/regions/" + r.name);
}

DsmModel DsmModel::load(const io::ModelReader& reader)
{
    const std::string g = "/tracker";
    reader.require(g);
    const auto bad = [&](const std::string& what) { return FormatError(withPath(reader.path(), "/tracker: " + what)); };
    if (!reader.hasAttribute(g, "format_version")) throw bad("no format_version attribute (not a DSM tracker).");
    const std::int64_t version = reader.intAttribute(g, "format_version");
    if (version != kTrackerFormatVersion)
        throw bad("unknown tracker format version " + std::to_string(version) + " (this build reads version " +
                  std::to_string(kTrackerFormatVersion) + ").");
    auto data = std::make_shared<Data>();
    DsmOptions& o = data->options;
    o.patchSize = static_cast<int>(reader.intAttribute(g, "patch_size"));
    o.starts = static_cast<int>(reader.intAttribute(g, "starts"));
    o.maxIterations = static_cast<int>(reader.intAttribute(g, "max_iterations"));
    o.shapeEnergy = reader.doubleAttribute(g, "shape_energy");
    o.profileEnergy = reader.doubleAttribute(g, "profile_energy");
    o.smoothing = reader.doubleAttribute(g, "smoothing");
    o.normaliseProfiles = reader.intAttribute(g, "normalise_profiles") != 0;
    o.initialStep = reader.doubleAttribute(g, "initial_step");
    o.tolerance = reader.doubleAttribute(g, "tolerance");
    o.minModeSd = reader.doubleAttribute(g, "min_mode_sd");
    try {
        o.seed = std::stoull(reader.stringAttribute(g, "seed"));
    } catch (const std::logic_error&) {
        throw bad("the seed attribute is not a number.");
    }
    o.regions = splitCommas(reader.stringAttribute(g, "regions"));
    try {
        o.validate();
    } catch (const InvalidArgument& e) {
        throw bad(std::string("stored options are invalid: ") + e.what());
    }
    data->frames = static_cast<int>(reader.intAttribute(g, "training_frames"));
    data->width = static_cast<int>(reader.intAttribute(g, "frame_width"));
    data->height = static_cast<int>(reader.intAttribute(g, "frame_height"));
    for (const std::string& r : o.regions) {
        detail::RegionModel m = detail::loadRegion(reader, g + "/regions/" + r, r, o.patchSize);
        if (m.starts.cols() > o.starts) throw bad("region " + r + " has more start shapes than 'starts'.");
        data->regions.push_back(std::move(m));
    }
    DsmModel m;
    m.data_ = std::move(data);
    return m;
}

}  // namespace hf::track
