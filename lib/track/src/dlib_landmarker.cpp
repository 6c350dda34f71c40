// Detect-or-follow logic of the dlib bootstrap; see dlib_landmarker.hpp for
// the confidence model.
#include "hierface/track/dlib_landmarker.hpp"

#include "hierface/core/error.hpp"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_processing/shape_predictor.h>
#include <dlib/image_transforms/interpolation.h>
#include <dlib/opencv/cv_image.h>

#include <opencv2/core.hpp>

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
    dlib::array2d<unsigned char> upsampled;  // only with opt.upsample > 0

    bool following = false;
    int sinceDetect = 0;
    Landmarks last;
    cv::Rect2d detectBox;
    Eigen::RowVector2d detectCentroid;
    double detectConfidence = 0.0;
    double detectContrast = 0.0;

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

    DlibResult detect(const cv::Mat& gray)
    {
        DlibResult r;
        r.detected = true;
        dets.clear();
        const dlib::cv_image<unsigned char> img(gray);
        double scale = 1.0;
        if (opt.upsample == 0) {
            detector(img, dets);
        } else {
            dlib::pyramid_up(img, upsampled, dlib::pyramid_down<2>());
            scale = static_cast<double>(gray.cols) / upsampled.nc();
            for (int k = 1; k < opt.upsample; ++k) {
                dlib::pyramid_up(upsampled, dlib::pyramid_down<2>());
                scale = static_cast<double>(gray.cols) / upsampled.nc();
            }
            detector(upsampled, dets);
        }
        if (dets.empty()) return r;
        // Largest face wins; boxes within 10 % of each other are the same
        // pyramid level (dlib's boxes come in steps of 6/5), so the score decides.
        const auto best = std::max_element(dets.begin(), dets.end(), [](const auto& a, const auto& b) {
            const double aa = static_cast<double>(a.rect.area()), ab = static_cast<double>(b.rect.area());
            if (std::abs(aa - ab) <= 0.1 * std::max(aa, ab)) return a.detection_confidence < b.detection_confidence;
            return aa < ab;
        });
        const dlib::rectangle& d = best->rect;
        r.box = cv::Rect2d(d.left() * scale, d.top() * scale, d.width() * scale, d.height() * scale);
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
