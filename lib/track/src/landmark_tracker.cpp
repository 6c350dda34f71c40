// Method dispatch over the dlib bootstrap and the thesis tracker.
#include "hierface/track/landmark_tracker.hpp"

#include "hierface/core/enum_names.hpp"
#include "hierface/core/error.hpp"
#include "hierface/core/model_cache.hpp"

#include "hierface/io/model_file.hpp"
#include "hierface/track/dsm_tracker.hpp"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <optional>

namespace hf::track {

namespace {
constexpr EnumName<TrackMethod> kMethodNames[] = {
    {TrackMethod::Dlib, "dlib"}, {TrackMethod::Dsm, "dsm"}, {TrackMethod::Hybrid, "hybrid"}};
}  // namespace

const char* methodName(TrackMethod method)
{
    return enumName(kMethodNames, method);
}

TrackMethod parseTrackMethod(const std::string& name)
{
    return parseEnum(kMethodNames, name, "tracking method");
}


void TrackerOptions::validate() const
{
    dlib.validate();
    if (!(minDsmConfidence >= 0.0 && minDsmConfidence <= 1.0))
        throw InvalidArgument("The minimum DSM confidence must be in [0, 1], got " + std::to_string(minDsmConfidence) + ".");
}

namespace {

FrameResult noFace()
{
    FrameResult r;
    r.points.setConstant(std::numeric_limits<double>::quiet_NaN());
    return r;
}

FrameResult fromDlib(const DlibResult& d)
{
    FrameResult r = noFace();
    r.faces = d.faces;
    if (!d.found) return r;
    r.found = true;
    r.points = d.points;
    r.confidence = d.confidence;
    r.method = "dlib";
    r.box = d.box;
    return r;
}

[[noreturn]] void needModel(const std::string& path)
{
    if (path.empty())
        throw InvalidArgument("The dsm and hybrid methods need a speaker model with a /tracker group (set the model).");
    throw FormatError(withPath(path, "the dsm method needs a model with a /tracker group."));
}

}  // namespace

struct LandmarkTracker::Impl {
    TrackerOptions opt;
    DlibLandmarker dlib;
    std::optional<DsmTracker> dsm;
    bool dsmFollowing = false;
    Landmarks previous;

    explicit Impl(const TrackerOptions& o) : opt(o), dlib(o.dlib) {}

    FrameResult refine(const cv::Mat& gray, const Landmarks& start, const char* method)
    {
        const TrackResult t = dsm->track(gray, start);
        FrameResult r;
        r.found = true;
        r.points = t.points;
        r.confidence = std::clamp(t.confidence, 0.0, 1.0);
        r.method = method;
        r.box = cv::Rect2d(t.points.col(0).minCoeff(), t.points.col(1).minCoeff(),
                           t.points.col(0).maxCoeff() - t.points.col(0).minCoeff(),
                           t.points.col(1).maxCoeff() - t.points.col(1).minCoeff());
        return r;
    }

    FrameResult trackDsm(const cv::Mat& gray)
    {
        if (dsmFollowing) {
            FrameResult r = refine(gray, previous, "dsm");
            if (r.confidence >= opt.minDsmConfidence) {
                previous = r.points;
                return r;
            }
        }
        // Start or re-start from a fresh dlib detection.
        dlib.reset();
        dsm->reset();
        const DlibResult d = dlib.process(gray);
        if (!d.found) {
            dsmFollowing = false;
            return fromDlib(d);
        }
        FrameResult r = refine(gray, d.points, "dsm");
        r.faces = d.faces;
        dsmFollowing = true;
        previous = r.points;
        return r;
    }

    FrameResult trackHybrid(const cv::Mat& gray)
    {
        const DlibResult d = dlib.process(gray);
        if (!d.found) {
            dsm->reset();
            return fromDlib(d);
        }
        FrameResult r = refine(gray, d.points, "hybrid");
        r.faces = d.faces;
        return r;
    }
};

LandmarkTracker::LandmarkTracker(const TrackerOptions& options)
{
    options.validate();
    if (options.method == TrackMethod::Dlib) {
        impl_ = std::make_unique<Impl>(options);
        return;
    }
    if (options.modelPath.empty()) needModel(options.modelPath);
    // One /tracker per model file per process (hf::ModelCache); each
    // tracker copies it, as its per-clip state lives beside the model.
    static ModelCache<DsmModel> cache(1);
    const std::shared_ptr<const DsmModel> model = cache.get(options.modelPath, [](const std::string& path) {
        const io::ModelReader reader(path);
        if (!reader.has("/tracker")) needModel(path);
        return std::make_shared<const DsmModel>(DsmModel::load(reader));
    }).model;
    impl_ = std::make_unique<Impl>(options);
    impl_->dsm.emplace(*model);
}

LandmarkTracker::LandmarkTracker(const TrackerOptions& options, const DsmModel& model)
{
    options.validate();
    impl_ = std::make_unique<Impl>(options);
    if (options.method != TrackMethod::Dlib) impl_->dsm.emplace(model);
}

LandmarkTracker::~LandmarkTracker() = default;
LandmarkTracker::LandmarkTracker(LandmarkTracker&&) noexcept = default;
LandmarkTracker& LandmarkTracker::operator=(LandmarkTracker&&) noexcept = default;

const TrackerOptions& LandmarkTracker::options() const { return impl_->opt; }

void LandmarkTracker::reset()
{
    impl_->dlib.reset();
    impl_->dsmFollowing = false;
    if (impl_->dsm) impl_->dsm->reset();
}

void LandmarkTracker::setPreferredFace(const cv::Rect2d& box) { impl_->dlib.setPreferredFace(box); }

FrameResult LandmarkTracker::process(const cv::Mat& gray)
{
    if (gray.type() != CV_8UC1) throw InvalidArgument("The landmark tracker needs an 8-bit grey frame.");
    switch (impl_->opt.method) {
    case TrackMethod::Dlib: return fromDlib(impl_->dlib.process(gray));
    case TrackMethod::Dsm: return impl_->trackDsm(gray);
    case TrackMethod::Hybrid: return impl_->trackHybrid(gray);
    }
    needModel(impl_->opt.modelPath);
}

LandmarkFrame toLandmarkFrame(const FrameResult& result, int index, double time)
{
    LandmarkFrame f;
    f.index = index;
    f.time = time;
    if (!result.found) return f;
    f.confidence = result.confidence;
    f.method = result.method;
    f.points = result.points;
    return f;
}

void toGray(const cv::Mat& frame, bool rgbOrder, cv::Mat& gray)
{
    // `gray` may view a caller's earlier grey frame: never convert into it.
    if (frame.type() != CV_8UC1 && !gray.empty() && (!gray.u || gray.u->refcount > 1)) gray.release();
    switch (frame.type()) {
    case CV_8UC1: gray = frame; return;
    case CV_8UC3: cv::cvtColor(frame, gray, rgbOrder ? cv::COLOR_RGB2GRAY : cv::COLOR_BGR2GRAY); return;
    case CV_8UC4: cv::cvtColor(frame, gray, rgbOrder ? cv::COLOR_RGBA2GRAY : cv::COLOR_BGRA2GRAY); return;
    default: throw InvalidArgument("Frames must be 8-bit with 1, 3 or 4 channels.");
    }
}

void drawLandmarks(cv::Mat& image, const Landmarks& points, const cv::Scalar& colour)
{
    if (image.depth() != CV_8U || image.channels() == 2 || image.channels() > 4)
        throw InvalidArgument("Landmarks can only be drawn into 8-bit images with 1, 3 or 4 channels.");
    if (!points.allFinite()) return;
    // Outline per region, closed for the eyes and lips; drawn thin so the
    // points stay visible when checking by eye.
    struct Stroke {
        int first, last;
        bool closed;
    };
    static const Stroke strokes[] = {{0, 16, false},  {17, 21, false}, {22, 26, false}, {27, 30, false},
                                     {31, 35, false}, {36, 41, true},  {42, 47, true},  {48, 59, true},
                                     {60, 67, true}};
    const int shift = 4;  // sub-pixel drawing: coordinates × 16
    auto fixed = [&](int i) {
        return cv::Point(static_cast<int>(std::lround(points(i, 0) * (1 << shift))),
                         static_cast<int>(std::lround(points(i, 1) * (1 << shift))));
    };
    std::vector<cv::Point> line;
    for (const Stroke& s : strokes) {
        line.clear();
        for (int i = s.first; i <= s.last; ++i) line.push_back(fixed(i));
        cv::polylines(image, line, s.closed, colour, 1, cv::LINE_AA, shift);
    }
    for (int i = 0; i < kNumLandmarks; ++i) cv::circle(image, fixed(i), 2 << shift, colour, cv::FILLED, cv::LINE_AA, shift);
}

}  // namespace hf::track
