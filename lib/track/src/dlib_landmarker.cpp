// Detect-or-follow logic of the dlib bootstrap; see dlib_landmarker.hpp for
// the confidence model.
#include "hierface/track/dlib_landmarker.hpp"

#include "hierface/core/error.hpp"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/image_transforms/interpolation.h>
#include <dlib/opencv/cv_image.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hf::track {

void DlibOptions::validate() const
{
    if (predictorPath.empty()) throw InvalidArgument("The dlib predictor path is empty.");
    if (detectInterval < 1)
        throw InvalidArgument("detect-interval must be at least 1, got " + std::to_string(detectInterval) + ".");
    if (!(minConfidence >= 0.0 && minConfidence <= 1.0))
        throw InvalidArgument("The minimum confidence must be in [0, 1], got " + std::to_string(minConfidence) + ".");
    if (upsample < 0 || upsample > 2)
        throw InvalidArgument("The detector upsampling must be 0, 1 or 2, got " + std::to_string(upsample) + ".");
    if (detectSize != 0 && detectSize < kMinDetectSize)
        throw InvalidArgument("The detection size must be 0 or at least " + std::to_string(kMinDetectSize) + ", got " +
                              std::to_string(detectSize) + ".");
    if (smallFrameSize < 0)
        throw InvalidArgument("The small-frame size must be >= 0, got " + std::to_string(smallFrameSize) + ".");
}

namespace {

// Frames smaller than this cannot hold a face the detector finds (its
// window is 80×80), so they are not handed to dlib at all.
constexpr int kMinFrameSide = 40;

double overlap(const cv::Rect2d& a, const cv::Rect2d& b)
{
    const double inter = (a & b).area();
    const double uni = a.area() + b.area() - inter;
    return uni > 0 ? inter / uni : 0.0;
}

// Grey-level standard deviation inside the box (clipped to the frame).
double contrastIn(const cv::Mat& gray, const cv::Rect2d& box)
{
    const cv::Rect r = cv::Rect(box) & cv::Rect(0, 0, gray.cols, gray.rows);
    if (r.width < 2 || r.height < 2) return 0.0;
    cv::Scalar mean, sd;
    cv::meanStdDev(gray(r), mean, sd);
    return sd[0];
}

// Below this grey-level spread a frame is flat (black, a fade): it holds no
// face, and the full-resolution retry is not worth its time there.
constexpr double kFlatFrameContrast = 2.0;

dlib::rectangle toDlib(const cv::Rect2d& b)
{
    return dlib::rectangle(std::lround(b.x), std::lround(b.y), std::lround(b.x + b.width) - 1,
                           std::lround(b.y + b.height) - 1);
}

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }

}  // namespace

struct DlibLandmarker::Impl {
    DlibOptions opt;
    std::shared_ptr<const dlib::shape_predictor> predictor;
    dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
    std::vector<dlib::rect_detection> dets;  // reused between frames
    dlib::array2d<unsigned char> upsampled;  // pyramid-up steps (opt.upsample, small frames)
    cv::Mat reduced;                         // large frames at the detection size

    bool following = false;
    int sinceDetect = 0;
    Landmarks last;
    cv::Rect2d detectBox;
    Eigen::RowVector2d detectCentroid;
    double detectConfidence = 0.0;
    double detectContrast = 0.0;
    cv::Rect2d preferred;  // empty: the largest face

    // The detection box moved with the landmarks' centroid. Its size stays
    // that of the detection: re-deriving the size from predicted landmarks
    // feeds the predictor's scale error back into its next box and drifts.
    cv::Rect2d shifted(const Landmarks& p) const
    {
        const Eigen::RowVector2d c = p.colwise().mean();
        return {detectBox.x + c(0) - detectCentroid(0), detectBox.y + c(1) - detectCentroid(1), detectBox.width,
                detectBox.height};
    }

    Landmarks predict(const cv::Mat& gray, const cv::Rect2d& box) const
    {
        const dlib::cv_image<unsigned char> img(gray);
        const dlib::full_object_detection shape = (*predictor)(img, toDlib(box));
        Landmarks p;
        for (int i = 0; i < kNumLandmarks; ++i) {
            p(i, 0) = static_cast<double>(shape.part(i).x());
            p(i, 1) = static_cast<double>(shape.part(i).y());
        }
        return p;
    }

    DlibResult follow(const cv::Mat& gray) const
    {
        DlibResult r;
        r.box = shifted(last);
        r.points = predict(gray, r.box);
        const cv::Rect2d implied = shifted(r.points);
        const double c = contrastIn(gray, implied);
        const double ratio = (c > 0 && detectContrast > 0) ? std::min(c / detectContrast, detectContrast / c) : 0.0;
        r.confidence = detectConfidence * overlap(r.box, implied) * ratio;
        r.found = true;
        return r;
    }

    // Runs the detector on `img` with `steps` pyramid-up steps; boxes in
    // `img` pixels divided by `shrink` (the factor img was reduced by).
    template <typename Image>
    void runDetector(const Image& img, int steps, double shrink)
    {
        dets.clear();
        double scale = 1.0 / shrink;
        if (steps == 0) {
            detector(img, dets);
        } else {
            dlib::pyramid_up(img, upsampled, dlib::pyramid_down<2>());
            for (int k = 1; k < steps; ++k) dlib::pyramid_up(upsampled, dlib::pyramid_down<2>());
            scale = static_cast<double>(img.nc()) / upsampled.nc() / shrink;
            detector(upsampled, dets);
        }
        for (auto& d : dets)
            d.rect = dlib::rectangle(std::lround(d.rect.left() * scale), std::lround(d.rect.top() * scale),
                                     std::lround((d.rect.right() + 1) * scale) - 1,
                                     std::lround((d.rect.bottom() + 1) * scale) - 1);
    }

    // Detection at every frame size (issue 21). The HOG window is 80×80, so
    // the detector finds faces from about 80 px up, and its cost grows with
    // the pixel count. Large frames are first searched reduced so their
    // shorter side is opt.detectSize (a 1080p frame: 2.25× fewer pixels per
    // side, 5× faster), where any face of at least 80·(side/detectSize) px
    // is found; when nothing is found there the full frame is searched too,
    // so no face the full-resolution detector finds is lost. Small frames
    // (shorter side below opt.smallFrameSize) that show no face at their
    // size are searched again doubled, for faces of 40-80 px. The box goes
    // back to full-frame pixels and the shape predictor always runs on the
    // full-resolution frame.
    void findFaces(const cv::Mat& gray)
    {
        const int side = std::min(gray.cols, gray.rows);
        const double shrink = opt.detectSize > 0 && side > opt.detectSize ? double(opt.detectSize) / side : 1.0;
        if (shrink < 1.0) {
            cv::resize(gray, reduced, cv::Size(), shrink, shrink, cv::INTER_AREA);
            runDetector(dlib::cv_image<unsigned char>(reduced), opt.upsample, shrink);
            if (!dets.empty()) return;
            if (contrastIn(gray, cv::Rect2d(0, 0, gray.cols, gray.rows)) < kFlatFrameContrast) return;
        }
        const dlib::cv_image<unsigned char> img(gray);
        runDetector(img, opt.upsample, 1.0);
        if (dets.empty() && opt.upsample == 0 && side < opt.smallFrameSize) runDetector(img, 1, 1.0);
    }

    DlibResult detect(const cv::Mat& gray)
    {
        DlibResult r;
        r.detected = true;
        findFaces(gray);
        if (dets.empty()) return r;
        for (const auto& d : dets) r.faces.emplace_back(d.rect.left(), d.rect.top(), d.rect.width(), d.rect.height());
        // Largest face wins; boxes within 10 % of each other are the same
        // pyramid level (dlib's boxes come in steps of 6/5), so the score decides.
        auto best = std::max_element(dets.begin(), dets.end(), [](const auto& a, const auto& b) {
            const double aa = static_cast<double>(a.rect.area()), ab = static_cast<double>(b.rect.area());
            if (std::abs(aa - ab) <= 0.1 * std::max(aa, ab)) return a.detection_confidence < b.detection_confidence;
            return aa < ab;
        });
        if (!preferred.empty()) {
            // A chosen face: the box on it, or none (never another face).
            double bestIou = 0.2;
            best = dets.end();
            for (auto it = dets.begin(); it != dets.end(); ++it) {
                const double v = overlap(preferred, cv::Rect2d(it->rect.left(), it->rect.top(), it->rect.width(),
                                                               it->rect.height()));
                if (v >= bestIou) best = it, bestIou = v;
            }
            if (best == dets.end()) return r;
        }
        const dlib::rectangle& d = best->rect;
        r.box = cv::Rect2d(d.left(), d.top(), d.width(), d.height());
        r.points = predict(gray, r.box);
        r.confidence = sigmoid(1.0 + 2.0 * best->detection_confidence);
        r.found = true;
        return r;
    }
};

DlibLandmarker::DlibLandmarker(const DlibOptions& options) : impl_(std::make_unique<Impl>())
{
    options.validate();
    impl_->opt = options;
    impl_->predictor = sharedShapePredictor(options.predictorPath);
}

DlibLandmarker::~DlibLandmarker() = default;
DlibLandmarker::DlibLandmarker(DlibLandmarker&&) noexcept = default;
DlibLandmarker& DlibLandmarker::operator=(DlibLandmarker&&) noexcept = default;

const DlibOptions& DlibLandmarker::options() const { return impl_->opt; }

void DlibLandmarker::reset()
{
    impl_->following = false;
    impl_->sinceDetect = 0;
}

void DlibLandmarker::setPreferredFace(const cv::Rect2d& box) { impl_->preferred = box; }

Landmarks DlibLandmarker::predict(const cv::Mat& gray, const cv::Rect2d& box) const
{
    if (gray.type() != CV_8UC1) throw InvalidArgument("The dlib landmarker needs an 8-bit grey frame.");
    return impl_->predict(gray, box);
}

DlibResult DlibLandmarker::process(const cv::Mat& gray)
{
    if (gray.type() != CV_8UC1) throw InvalidArgument("The dlib landmarker needs an 8-bit grey frame.");
    Impl& m = *impl_;
    DlibResult none;
    none.points.setConstant(std::numeric_limits<double>::quiet_NaN());
    if (gray.cols < kMinFrameSide || gray.rows < kMinFrameSide) {
        reset();
        return none;
    }
    if (m.following && m.sinceDetect < m.opt.detectInterval) {
        DlibResult r = m.follow(gray);
        if (r.confidence >= m.opt.minConfidence) {
            ++m.sinceDetect;
            m.last = r.points;
            return r;
        }
    }
    DlibResult r = m.detect(gray);
    if (!r.found) {
        reset();
        none.detected = true;
        none.faces = std::move(r.faces);
        return none;
    }
    m.following = true;
    m.sinceDetect = 1;
    m.last = r.points;
    m.detectBox = r.box;
    m.detectCentroid = r.points.colwise().mean();
    m.detectConfidence = r.confidence;
    m.detectContrast = contrastIn(gray, r.box);
    return r;
}

}  // namespace hf::track
