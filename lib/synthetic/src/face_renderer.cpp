#include "hierface/synthetic/face_renderer.hpp"

#include "hierface/core/error.hpp"
#include "hierface/synthetic/rng.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace hf::synthetic {

namespace {

// Sub-pixel drawing: OpenCV takes fixed-point coordinates with kShift
// fractional bits, which keeps anti-aliased edges exactly where the
// landmarks are instead of rounding them to whole pixels.
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;

using Poly = std::vector<cv::Point2d>;

cv::Point2d pt(const Landmarks& s, int i)
{
    return {s(i, 0), s(i, 1)};
}

Poly pts(const Landmarks& s, std::initializer_list<int> idx)
{
    Poly p;
    for (int i : idx) p.push_back(pt(s, i));
    return p;
}

std::vector<cv::Point> fixedPoint(const Poly& p)
{
    std::vector<cv::Point> out(p.size());
    for (size_t i = 0; i < p.size(); ++i)
        out[i] = {static_cast<int>(std::lround(p[i].x * kOne)), static_cast<int>(std::lround(p[i].y * kOne))};
    return out;
}

cv::Point fixedPoint(const cv::Point2d& p)
{
    return {static_cast<int>(std::lround(p.x * kOne)), static_cast<int>(std::lround(p.y * kOne))};
}

// Catmull-Rom through every control point (the curve passes through the
// landmarks, so drawn contours meet them exactly), end points repeated.
// perSegment: samples per span between two landmarks. 6 is plenty for the
// 5-10 px spacing of lid and brow landmarks; callers pass 4-5 for the
// gentler jaw, nose and lip curves.
Poly spline(const Poly& c, int perSegment = 6)
{
    Poly out;
    const int n = static_cast<int>(c.size());
    if (n < 3) return c;
    for (int i = 0; i + 1 < n; ++i) {
        const cv::Point2d p0 = c[std::max(0, i - 1)], p1 = c[i], p2 = c[i + 1],
                          p3 = c[std::min(n - 1, i + 2)];
        for (int k = 0; k < perSegment; ++k) {
            const double t = static_cast<double>(k) / perSegment, t2 = t * t, t3 = t2 * t;
            // The uniform Catmull-Rom basis; the ½ is part of its matrix.
            out.push_back(0.5 * ((2.0 * p1) + (-p0 + p2) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t2 +
                                 (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * t3));
        }
    }
    out.push_back(c.back());
    return out;
}

Poly concat(Poly a, const Poly& b, bool reverseB)
{
    if (reverseB)
        a.insert(a.end(), b.rbegin(), b.rend());
    else
        a.insert(a.end(), b.begin(), b.end());
    return a;
}

cv::Rect bounds(const Poly& p, int margin, const cv::Size& frame)
{
    // ±1e9: "no point yet", far beyond any frame coordinate.
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const auto& q : p) {
        x0 = std::min(x0, q.x);
        y0 = std::min(y0, q.y);
        x1 = std::max(x1, q.x);
        y1 = std::max(y1, q.y);
    }
    // + 2: one pixel for the floor/ceil rounding of each edge, so the box
    // still holds the anti-aliased fringe when margin is 0.
    cv::Rect r(static_cast<int>(std::floor(x0)) - margin, static_cast<int>(std::floor(y0)) - margin,
               static_cast<int>(std::ceil(x1 - x0)) + 2 * margin + 2,
               static_cast<int>(std::ceil(y1 - y0)) + 2 * margin + 2);
    return r & cv::Rect(0, 0, frame.width, frame.height);
}

cv::Scalar scalar(const cv::Vec3f& c, double k = 1.0)
{
    return {c[0] * k, c[1] * k, c[2] * k};
}

// n vertices: 40 keep a 15 px ellipse's polygon within a few hundredths of
// a pixel of the curve; smaller shapes pass fewer.
Poly ellipsePoly(cv::Point2d c, double ax, double ay, int n = 40)
{
    Poly p(n);
    for (int k = 0; k < n; ++k) {
        const double t = 2.0 * M_PI * k / n;
        p[k] = {c.x + ax * std::cos(t), c.y + ay * std::sin(t)};
    }
    return p;
}

Poly transform(const Eigen::Matrix<double, 2, 3>& a, const Poly& p)
{
    Poly out(p.size());
    for (size_t i = 0; i < p.size(); ++i)
        out[i] = {a(0, 0) * p[i].x + a(0, 1) * p[i].y + a(0, 2), a(1, 0) * p[i].x + a(1, 1) * p[i].y + a(1, 2)};
    return out;
}

// Fills `poly` with colour * texture (channel `ch` of the CV_32FC2 map),
// anti-aliased: the mask is rasterised once in the polygon's box.
void fillTextured(cv::Mat& canvas, cv::Mat& mask, const cv::Mat& tex, int ch, const Poly& poly,
                  const cv::Vec3f& colour)
{
    // 2 px margin: LINE_AA spreads coverage about a pixel beyond the edge.
    const cv::Rect r = bounds(poly, 2, canvas.size());
    if (r.empty()) return;
    mask(r).setTo(0);
    const std::vector<std::vector<cv::Point>> contour{fixedPoint(poly)};
    cv::fillPoly(mask, contour, cv::Scalar(255), cv::LINE_AA, kShift);
    for (int y = r.y; y < r.y + r.height; ++y) {
        const uchar* m = mask.ptr<uchar>(y);
        const cv::Vec2f* t = tex.ptr<cv::Vec2f>(y);
        cv::Vec3b* d = canvas.ptr<cv::Vec3b>(y);
        for (int x = r.x; x < r.x + r.width; ++x) {
            if (!m[x]) continue;
            // Coverage 0..255 as a 0..1 blend weight.
            const float a = m[x] * (1.0f / 255.0f), k = t[x][ch];
            for (int c = 0; c < 3; ++c)
                d[x][c] = cv::saturate_cast<uchar>(d[x][c] + a * (colour[c] * k - d[x][c]));
        }
    }
}

// Smooth noise with unit standard deviation: blurred white noise,
// renormalised. sigmaX/sigmaY set the grain (anisotropic for hair).
cv::Mat smoothNoise(Rng& rng, cv::Size size, double sigmaX, double sigmaY)
{
    cv::Mat n(size, CV_32F);
    for (int y = 0; y < size.height; ++y) {
        float* p = n.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) p[x] = static_cast<float>(rng.normal());
    }
    cv::GaussianBlur(n, n, cv::Size(0, 0), sigmaX, sigmaY, cv::BORDER_REFLECT);
    cv::Scalar mean, sd;
    cv::meanStdDev(n, mean, sd);
    // 1e-6 only guards a degenerate (constant) field against division by 0.
    n = (n - mean[0]) / std::max(1e-6, sd[0]);
    return n;
}

// Colour c with each BGR channel moved by N(0, sd²) grey levels and kept in 0..255.
cv::Vec3f jitter(Rng& rng, cv::Vec3f c, double sd)
{
    for (int k = 0; k < 3; ++k) c[k] = static_cast<float>(std::clamp(c[k] + rng.normal(0.0, sd), 0.0, 255.0));
    return c;
}

}  // namespace

FaceRenderer::FaceRenderer(const FaceModel& model, std::uint64_t seed, const RenderOptions& options)
    : model_(model), opt_(options)
{
    // 200 px: the face (146 px wide, jaw 140..250 px down, see face_model.cpp)
    // and its hair and shoulders need about that much frame.
    if (opt_.width < 200 || opt_.height < 200)
        throw InvalidArgument("synthetic frame size " + std::to_string(opt_.width) + "x" +
                              std::to_string(opt_.height) + " is too small; it must be at least 200x200.");
    if (!(opt_.noiseSigma >= 0.0)) throw InvalidArgument("synthetic sensor noise sigma must be >= 0.");
    // 0xFACE: a stream tag, so the look's numbers are independent of other
    // streams drawn from the same seed.
    Rng rng(mixSeed(seed, 0xFACE));
    const cv::Size size(opt_.width, opt_.height);

    // One speaker per seed: GRID-like blue background, light skin, dark hair.
    // Colours are BGR in 0..255, chosen by eye to look GRID-like; the jitter
    // s.d. (grey levels) lets seeds differ without leaving the type.
    // skinScale: a 0.9-1.05 brightness factor shared by skin and lips, so
    // speakers range from slightly darker to slightly lighter.
    const float skinScale = static_cast<float>(rng.uniform(0.9, 1.05));
    look_.background = jitter(rng, {210.f, 168.f, 40.f}, 6.0);                   // studio blue
    look_.skin = jitter(rng, cv::Vec3f(128.f, 152.f, 218.f) * skinScale, 4.0);   // light skin
    look_.lipUpper = jitter(rng, cv::Vec3f(95.f, 90.f, 172.f) * skinScale, 4.0); // redder, darker than skin
    look_.lipLower = look_.lipUpper * 1.12f;  // the lower lip faces the light: 12 % brighter
    look_.hair = jitter(rng, {30.f, 42.f, 62.f}, 5.0);  // dark brown
    look_.brow = look_.hair * 0.85f;                   // brows a little darker than the hair
    look_.lash = {25.f, 25.f, 35.f};                   // near black
    look_.iris = jitter(rng, {80.f, 95.f, 105.f}, 15.0);  // grey-brown; the widest jitter, eyes vary most
    look_.sclera = {205.f, 212.f, 220.f};              // off-white, darker than a highlight
    look_.mouth = {28.f, 22.f, 45.f};                  // dark cavity
    look_.teeth = {190.f, 208.f, 220.f};               // slightly yellow white
    look_.tongue = {70.f, 70.f, 140.f};                // dull red
    look_.shirt = jitter(rng, {150.f, 115.f, 90.f}, 12.0);  // blue-grey, free to vary: trackers ignore it

    // Background: brighter behind the head, darker towards the bottom,
    // faint blotches, as a lit studio backdrop.
    background_.create(size, CV_8UC3);
    // σ 25 px: blotches the size of a head, far coarser than any facial detail.
    const cv::Mat blotch = smoothNoise(rng, size, 25.0, 25.0);
    for (int y = 0; y < size.height; ++y) {
        cv::Vec3b* d = background_.ptr<cv::Vec3b>(y);
        const float* b = blotch.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) {
            // The light spot is centred behind the head (half the width, 40 % of
            // the height down). Brightness is 1.06 at its centre and falls with
            // the squared distance (0.35 per squared frame size: 0.85-0.92 in
            // the corners); the blotches vary it by ±2 % (1 s.d.).
            const double dx = (x - 0.5 * size.width) / size.width, dy = (y - 0.4 * size.height) / size.height;
            const double k = (1.06 - 0.35 * (dx * dx + dy * dy)) * (1.0 + 0.02 * b[x]);
            for (int c = 0; c < 3; ++c) d[x][c] = cv::saturate_cast<uchar>(look_.background[c] * k);
        }
    }

    // Rigid texture in pose-zero coordinates: skin = rounded-head shading
    // times three octaves of pores/blotches; hair = vertical strands.
    // Grain σ in px: 0.8 (pores, about a pixel: texture for the trackers'
    // patches), 3 (skin blotches), 10 (broad tone changes); strands are 0.9 px
    // across and 5 px along, so hair reads as vertical streaks.
    const cv::Mat n1 = smoothNoise(rng, size, 0.8, 0.8), n2 = smoothNoise(rng, size, 3.0, 3.0),
                  n3 = smoothNoise(rng, size, 10.0, 10.0), strands = smoothNoise(rng, size, 0.9, 5.0);
    texCanon_.create(size, CV_32FC2);
    const Landmarks& m = model_.meanShape();
    // The head as an ellipse for the shading: centred on the nose line (point
    // 30), 10 px above the middle of bridge top (27) and chin (8) because the
    // cranium extends the head upwards; half-width 6 px beyond the jaw's ends
    // (0, 16) for the cheeks' curve; half-height 70 px more than half the
    // bridge-to-chin span to take in the forehead and crown.
    const double cx = m(30, 0), cy = 0.5 * (m(27, 1) + m(8, 1)) - 10.0;
    const double ax = 0.5 * (m(16, 0) - m(0, 0)) + 6.0, ay = 0.5 * (m(8, 1) - m(27, 1)) + 70.0;
    for (int y = 0; y < size.height; ++y) {
        cv::Vec2f* t = texCanon_.ptr<cv::Vec2f>(y);
        for (int x = 0; x < size.width; ++x) {
            const double u = (x - cx) / ax, v = (y - cy) / ay;
            // 0.6: a face curves away less from brow to chin than across the
            // cheeks, so the shading falls off more slowly vertically.
            // Lambert-like: 1.02 facing the camera, 0.78 at the rim (about a
            // quarter darker, as under frontal studio light).
            const double r2 = std::min(1.0, u * u + 0.6 * v * v);
            const double shading = 0.78 + 0.24 * std::sqrt(1.0 - r2);
            // Each octave modulates the skin by 2-2.5 % (1 s.d.): visible grain
            // for the trackers, too faint to read as blemishes.
            const double tex = 1.0 + 0.025 * n1.at<float>(y, x) + 0.02 * n2.at<float>(y, x) + 0.025 * n3.at<float>(y, x);
            t[x][0] = static_cast<float>(shading * tex);
            // Hair: strands ±30 %, broad tone ±10 %, never below 30 % of the
            // hair colour (no holes where the noise dips).
            t[x][1] = static_cast<float>(std::max(0.3, 1.0 + 0.3 * strands.at<float>(y, x) + 0.1 * n3.at<float>(y, x)));
        }
    }

    // Rigid outlines (pose-zero): hair behind the head, fringe, ears, neck.
    // Ears: centred 6 px below jaw points 1/15 and 4 px outside them, 7 × 15 px
    // half-axes (a tall oval peeking out beside the cheek); 24 vertices
    // suffice at that size.
    const double earY = m(1, 1) + 6.0;
    // Hair mass behind the head: centred 10 px above the brow top (19), with
    // half-axes 12 px wider than the shading ellipse's and 72 px high, so it
    // shows around the temples and above the forehead; 48 vertices for its
    // size.
    hairBack_ = ellipsePoly({cx, m(19, 1) - 10.0}, ax + 12.0, 72.0, 48);
    ears_[0] = ellipsePoly({m(1, 0) - 4.0, earY}, 7.0, 15.0, 24);
    ears_[1] = ellipsePoly({m(15, 0) + 4.0, earY}, 7.0, 15.0, 24);
    // Neck: ±40 px at jaw points 4/12, widening to ±42 px at y 268 and ±55 px
    // at y 300, which is below the 288 px frame, so it runs off the bottom.
    neck_ = {{cx - 40.0, m(4, 1)}, {cx + 40.0, m(12, 1)}, {cx + 42.0, 268.0}, {cx + 55.0, 300.0},
             {cx - 55.0, 300.0}, {cx - 42.0, 268.0}};
    const auto& arc = model_.foreheadArc();
    // Fringe: its lower edge, the hairline, runs right to left just outside
    // the jaw's ends (±1 px), one vertex every 5 px. It sits at y 86 in the
    // middle (about 30 px above the brows) and drops by 44 px at the sides
    // along |u|⁴ (flat across the forehead, steep at the temples). Alternate
    // vertices move 0.5-3.5 px up or down so the edge is ragged like hair.
    const double xl = m(0, 0) - 1.0, xr = m(16, 0) + 1.0;
    for (double x = xr; x >= xl; x -= 5.0) {
        const double u = (x - cx) / (0.5 * (xr - xl));
        const double jag = (static_cast<int>((x - xl) / 5.0) % 2 ? 1.0 : -1.0) * rng.uniform(0.5, 3.5);
        fringe_.push_back({x, 86.0 + 44.0 * std::pow(std::abs(u), 4.0) + jag});
    }
    // Then to 4 px above and 4 px outside jaw point 0 (ear level, image
    // left), back over the crown along the forehead arc made 8 % wider and
    // 9 px higher (so the hair covers the face polygon's upper edge), and
    // down beside point 16 the same way.
    fringe_.push_back({xl - 3.0, m(0, 1) - 4.0});
    for (int k = static_cast<int>(arc.rows()) - 1; k >= 0; --k) {
        const double dx = arc(k, 0) - cx;
        fringe_.push_back({cx + 1.08 * dx, arc(k, 1) - 9.0});
    }
    fringe_.push_back({xr + 3.0, m(16, 1) - 4.0});

    canvas_.create(size, CV_8UC3);
    shade_.create(size, CV_32F);
    noise_.create(size, CV_32FC3);
    mask_.create(size, CV_8U);
    layer_.create(size, CV_8UC3);
    tex_.create(size, CV_32FC2);
}

cv::Mat FaceRenderer::render(const Landmarks& pts, const FacePose& pose, const FrameLighting& light,
                             std::uint64_t noiseSeed)
{
    cv::Mat out;
    render(pts, pose, light, noiseSeed, out);
    return out;
}

void FaceRenderer::render(const Landmarks& p, const FacePose& pose, const FrameLighting& light,
                          std::uint64_t noiseSeed, cv::Mat& out)
{
    const Eigen::Matrix<double, 2, 3> a = model_.poseMatrix(pose);
    cv::Mat warp(2, 3, CV_64F);
    for (int r = 0; r < 2; ++r)
        for (int c = 0; c < 3; ++c) warp.at<double>(r, c) = a(r, c);
    cv::warpAffine(texCanon_, tex_, warp, tex_.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);

    background_.copyTo(canvas_);
    shade_.setTo(0);
    drawRigidLayers(a, p);
    drawShading(p);

    // Brows: a band hanging below the landmark line (iBUG puts the brow
    // points on its upper edge), thicker at the inner end.
    for (int side = 0; side < 2; ++side) {
        // 6 samples per span: the brow's spans are about 10 px long.
        const Poly c = spline(side == 0 ? pts(p, {17, 18, 19, 20, 21}) : pts(p, {22, 23, 24, 25, 26}), 6);
        Poly upper, lower;
        const int n = static_cast<int>(c.size());
        for (int i = 0; i < n; ++i) {
            const cv::Point2d d = c[std::min(n - 1, i + 1)] - c[std::max(0, i - 1)];
            const double len = std::max(1e-6, std::hypot(d.x, d.y));  // guards coincident samples
            const cv::Point2d nrm(-d.y / len, d.x / len);  // points down for left-to-right curves
            const double inner = side == 0 ? static_cast<double>(i) / (n - 1) : 1.0 - static_cast<double>(i) / (n - 1);
            // 2.5 px at the tail, 6.5 px at the inner end, growing fastest near
            // the tail (power 0.7) so the brow looks full rather than wedge-like.
            const double thick = 2.5 + 4.0 * std::pow(inner, 0.7);
            // The upper edge 0.4 px above the landmarks: with anti-aliasing the
            // visible edge then falls on the landmark line.
            upper.push_back(c[i] - 0.4 * nrm);
            lower.push_back(c[i] + thick * nrm);
        }
        fillTextured(canvas_, mask_, tex_, 1, concat(upper, lower, true), look_.brow);
    }

    drawEye(p, 36);
    drawEye(p, 42);

    // Nostrils: dark ellipses just above the lower nose contour: centred
    // 1.3 px above the middle of 31-32 (34-35), half-axes 3.2 × 1.7 px along
    // that segment, 32 % of the skin tone.
    for (int side = 0; side < 2; ++side) {
        const cv::Point2d q0 = pt(p, side == 0 ? 31 : 35), q1 = pt(p, side == 0 ? 32 : 34);
        const cv::Point2d c = 0.5 * (q0 + q1) + cv::Point2d(0.0, -1.3);
        const double ang = std::atan2(q1.y - q0.y, q1.x - q0.x) * 180.0 / M_PI;
        cv::ellipse(canvas_, fixedPoint(c), cv::Size(static_cast<int>(3.2 * kOne), static_cast<int>(1.7 * kOne)),
                    ang, 0, 360, scalar(look_.skin, 0.32), cv::FILLED, cv::LINE_AA, kShift);
    }

    drawMouth(p);

    // Fringe over the forehead, moving rigidly with the head.
    fillTextured(canvas_, mask_, tex_, 1, transform(a, fringe_), look_.hair);

    finish(light, noiseSeed, out);
}

void FaceRenderer::drawRigidLayers(const Eigen::Matrix<double, 2, 3>& a, const Landmarks& p)
{
    fillTextured(canvas_, mask_, tex_, 1, transform(a, hairBack_), look_.hair);
    // The neck and shoulders follow the head's translation only partly: half
    // of its sideways shift and 30 % of its vertical one (the head moves on
    // the neck; the body stays nearly still), and none of its rotation.
    const Eigen::Vector2d piv = model_.pivot();
    const Eigen::Vector2d t = a.col(2) - piv + a.leftCols<2>() * piv;  // the pose's translation
    Eigen::Matrix<double, 2, 3> body = Eigen::Matrix<double, 2, 3>::Zero();
    body(0, 0) = body(1, 1) = 1.0;
    body(0, 2) = 0.5 * t.x();
    body(1, 2) = 0.3 * t.y();
    // The neck is in the chin's shadow: 72 % of the skin tone.
    fillTextured(canvas_, mask_, tex_, 0, transform(body, neck_), look_.skin * 0.72f);
    // Shoulders (px from the centre line and the frame's bottom edge h): the
    // outline rises from below the frame at ±165 px to the shoulder tops
    // (42 px up at ±45 px), with a V neckline dipping to 8 px above the bottom.
    const double cx = model_.pivot().x(), h = opt_.height;
    const Poly shirt = {{cx - 165.0, h + 5.0}, {cx - 150.0, h - 22.0}, {cx - 100.0, h - 36.0},
                        {cx - 45.0, h - 42.0}, {cx, h - 8.0},          {cx + 45.0, h - 42.0},
                        {cx + 100.0, h - 36.0}, {cx + 150.0, h - 22.0}, {cx + 165.0, h + 5.0}};
    fillTextured(canvas_, mask_, tex_, 0, transform(body, shirt), look_.shirt);
    // Ears 10 % darker than the face: they turn away from the light.
    for (const auto& ear : ears_) fillTextured(canvas_, mask_, tex_, 0, transform(a, ear), look_.skin * 0.9f);

    // Face: the jaw landmarks (which move with the mouth) closed by the
    // rigid forehead arc.
    Poly face = pts(p, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16});
    face = spline(face, 4);  // 4 samples per span: the jaw curves gently
    const auto& arcE = model_.foreheadArc();
    Poly arc;
    for (int k = 0; k < arcE.rows(); ++k) arc.push_back({arcE(k, 0), arcE(k, 1)});
    face = concat(face, transform(a, arc), false);
    fillTextured(canvas_, mask_, tex_, 0, face, look_.skin);
}

void FaceRenderer::drawShading(const Landmarks& p)
{
    // Soft shadows and highlights, blurred and multiplied in at the end:
    // nose sides and underside, eye sockets, lid creases, under the lower
    // lip, mouth corners, under the chin. Values are the fraction of light
    // removed (negative: a highlight adds light); offsets and sizes are in
    // pixels of the 146 px wide face and were set by eye. All shading stays
    // at or below 25 %, so it gives the trackers texture without hiding the
    // drawn features.
    const auto line = [&](cv::Point2d q0, cv::Point2d q1, double v, int w) {
        cv::line(shade_, fixedPoint(q0), fixedPoint(q1), cv::Scalar(v), w, cv::LINE_8, kShift);
    };
    const auto blob = [&](cv::Point2d c, double axx, double axy, double v) {
        cv::ellipse(shade_, fixedPoint(c), cv::Size(static_cast<int>(axx * kOne), static_cast<int>(axy * kOne)), 0, 0,
                    360, cv::Scalar(v), cv::FILLED, cv::LINE_8, kShift);
    };
    for (int side = -1; side <= 1; side += 2) {
        // Nose side: from 6.5 px beside and 6 px below the bridge top (27) to
        // 1 px outside and 5 px above the ala (31/35); 4 px wide, 18 %.
        const cv::Point2d top = pt(p, 27) + cv::Point2d(6.5 * side, 6.0);
        const cv::Point2d bottom = pt(p, side < 0 ? 31 : 35) + cv::Point2d(1.0 * side, -5.0);
        line(top, bottom, 0.18, 4);
    }
    for (int side = -1; side <= 1; side += 2) {
        // Ala crease: the outer half of a 4 × 5 px ellipse 3 px above and
        // 0.5 px outside the ala point, 2 px thick, 22 %.
        const cv::Point2d ala = pt(p, side < 0 ? 31 : 35);
        cv::ellipse(shade_, fixedPoint(ala + cv::Point2d(0.5 * side, -3.0)), cv::Size(static_cast<int>(4 * kOne), static_cast<int>(5 * kOne)),
                    0, side < 0 ? 90 : -90, side < 0 ? 270 : 90, cv::Scalar(0.22), 2, cv::LINE_8, kShift);
    }
    // Shadow 1.5 px under the lower nose contour, 3 px wide, 16 %; a 7 %
    // highlight (3.5 × 4 px) on the nose tip and a 5 % one (2 × 7 px) down the
    // upper bridge, where a frontal light catches the nose.
    const Poly under = spline(pts(p, {31, 32, 33, 34, 35}), 4);
    for (size_t i = 0; i + 1 < under.size(); ++i) line(under[i] + cv::Point2d(0, 1.5), under[i + 1] + cv::Point2d(0, 1.5), 0.16, 3);
    blob(pt(p, 30) + cv::Point2d(0, 1.0), 3.5, 4.0, -0.07);
    blob(0.5 * (pt(p, 27) + pt(p, 28)), 2.0, 7.0, -0.05);
    for (int base : {36, 42}) {
        // Eye socket: 9 % over a 16 × 8.5 px ellipse 2.5 px above the eye's
        // centre (a little wider than the 26 px eye); the lid crease 4 px above
        // the upper lid, 2 px wide, 10 %; a 5 % cheekbone highlight 15 × 10 px
        // 24 px below the eye.
        const cv::Point2d c = 0.5 * (pt(p, base) + pt(p, base + 3));
        blob(c + cv::Point2d(0, -2.5), 16.0, 8.5, 0.09);
        const Poly lid = spline(pts(p, {base, base + 1, base + 2, base + 3}), 4);
        for (size_t i = 0; i + 1 < lid.size(); ++i)
            line(lid[i] + cv::Point2d(0, -4.0), lid[i + 1] + cv::Point2d(0, -4.0), 0.10, 2);
        blob(c + cv::Point2d(0, 24.0), 15.0, 10.0, -0.05);
    }
    // Under the lower lip (5 px below point 57): a 13 × 3.5 px, 12 % shadow;
    // on the lower lip itself (between 57 and 66) a 7 × 1.6 px, 10 % sheen;
    // in the mouth corners (1 px outside 48/54) 2 × 2.5 px, 20 % dimples.
    const cv::Point2d lowerLip = pt(p, 57);
    blob(lowerLip + cv::Point2d(0, 5.0), 13.0, 3.5, 0.12);
    blob(0.5 * (pt(p, 57) + pt(p, 66)), 7.0, 1.6, -0.10);
    blob(pt(p, 48) + cv::Point2d(-1.0, 0.0), 2.0, 2.5, 0.2);
    blob(pt(p, 54) + cv::Point2d(1.0, 0.0), 2.0, 2.5, 0.2);
    // Under the chin: 3 px below jaw points 4-12, 5 px wide, 25 % (the
    // darkest shadow: it separates the moving jaw from the neck).
    const Poly jaw = spline(pts(p, {4, 5, 6, 7, 8, 9, 10, 11, 12}), 4);
    for (size_t i = 0; i + 1 < jaw.size(); ++i) line(jaw[i] + cv::Point2d(0, 3.0), jaw[i + 1] + cv::Point2d(0, 3.0), 0.25, 5);

    // Blur σ 2 px softens every edge above into shading; the face box grows
    // by 14 px (7 σ) so the blur's tails are not cut off.
    const cv::Rect face = bounds(pts(p, {0, 8, 16, 19, 24}), 14, shade_.size());
    cv::Mat roi = shade_(face);
    cv::GaussianBlur(roi, roi, cv::Size(0, 0), 2.0);
}

void FaceRenderer::drawEye(const Landmarks& p, int b)
{
    const Poly upper = spline(pts(p, {b, b + 1, b + 2, b + 3}), 6);
    const Poly lower = spline(pts(p, {b + 3, b + 4, b + 5, b}), 6);
    const Poly opening = concat(upper, Poly(lower.begin() + 1, lower.end() - 1), false);
    // 3 px margin around the opening for its anti-aliased edge.
    const cv::Rect r = bounds(opening, 3, canvas_.size());
    if (r.empty()) return;

    // Eyeball layer (sclera, iris, pupil, catch-light) shown through the
    // lid opening: as the lids close the opening shrinks to a line.
    const cv::Point2d c0 = pt(p, b), c1 = pt(p, b + 3);
    const double eyeW = std::hypot(c1.x - c0.x, c1.y - c0.y);
    // The eyeball sits 0.4 px above the corners' midpoint (the upper lid
    // arches more than the lower); the iris radius is 22 % of the eye's
    // width, so the iris spans 44 % of it, about a human eye's proportion.
    const cv::Point2d centre = 0.5 * (c0 + c1) + cv::Point2d(0.0, -0.4);
    const double ri = 0.22 * eyeW;
    cv::Mat layer = layer_(r), mask = mask_(r);
    layer.setTo(scalar(look_.sclera));
    const cv::Point off(r.x * static_cast<int>(kOne), r.y * static_cast<int>(kOne));
    cv::circle(layer, fixedPoint(centre) - off, static_cast<int>(ri * kOne), scalar(look_.iris), cv::FILLED, cv::LINE_AA, kShift);
    // A 1 px limbal ring at 60 % of the iris colour; the pupil, 45 % of the
    // iris radius, near black; a 1.1 px catch-light up and to the image left
    // (0.35 iris radii each way), where a frontal key light reflects.
    cv::circle(layer, fixedPoint(centre) - off, static_cast<int>(ri * kOne), scalar(look_.iris, 0.6), 1, cv::LINE_AA, kShift);
    cv::circle(layer, fixedPoint(centre) - off, static_cast<int>(0.45 * ri * kOne), cv::Scalar(12, 12, 15), cv::FILLED,
               cv::LINE_AA, kShift);
    cv::circle(layer, fixedPoint(centre + cv::Point2d(-0.35 * ri, -0.35 * ri)) - off, static_cast<int>(1.1 * kOne),
               cv::Scalar(245, 245, 245), cv::FILLED, cv::LINE_AA, kShift);
    mask.setTo(0);
    std::vector<cv::Point> fp = fixedPoint(opening);
    for (auto& q : fp) q -= off;
    cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{fp}, cv::Scalar(255), cv::LINE_AA, kShift);
    cv::Mat dst = canvas_(r);
    for (int y = 0; y < r.height; ++y) {
        const uchar* m = mask.ptr<uchar>(y);
        const cv::Vec3b* l = layer.ptr<cv::Vec3b>(y);
        cv::Vec3b* d = dst.ptr<cv::Vec3b>(y);
        for (int x = 0; x < r.width; ++x) {
            if (!m[x]) continue;
            const int a = m[x];
            // Integer blend by coverage a/255; + 127 rounds to nearest.
            for (int k = 0; k < 3; ++k) d[x][k] = static_cast<uchar>((l[x][k] * a + d[x][k] * (255 - a) + 127) / 255);
        }
    }
    // Lash line on the upper lid margin (2 px), a thin (1 px) lower lid at
    // 72 % of the skin tone.
    cv::polylines(canvas_, std::vector<std::vector<cv::Point>>{fixedPoint(upper)}, false, scalar(look_.lash), 2,
                  cv::LINE_AA, kShift);
    cv::polylines(canvas_, std::vector<std::vector<cv::Point>>{fixedPoint(lower)}, false, scalar(look_.skin, 0.72), 1,
                  cv::LINE_AA, kShift);
}

void FaceRenderer::drawMouth(const Landmarks& p)
{
    // 5 samples per span: the lip spans are 7-10 px.
    const Poly outerUpper = spline(pts(p, {48, 49, 50, 51, 52, 53, 54}), 5);
    const Poly outerLower = spline(pts(p, {54, 55, 56, 57, 58, 59, 48}), 5);
    const Poly innerUpper = spline(pts(p, {60, 61, 62, 63, 64}), 5);
    const Poly innerLower = spline(pts(p, {64, 65, 66, 67, 60}), 5);
    fillTextured(canvas_, mask_, tex_, 0, concat(outerUpper, innerUpper, true), look_.lipUpper);
    fillTextured(canvas_, mask_, tex_, 0, concat(outerLower, innerLower, true), look_.lipLower);

    // Mouth interior: dark cavity, upper teeth along the upper inner lip
    // and the tongue low in the opening.
    const Poly cavity = concat(innerUpper, Poly(innerLower.begin() + 1, innerLower.end() - 1), false);
    const double gap = p(66, 1) - p(62, 1);
    // Below 0.4 px the opening would be thinner than the lips' anti-aliased
    // edges: treat the lips as shut (closed inner lips have gap 0,
    // face_model.cpp).
    if (gap > 0.4) {
        const cv::Rect r = bounds(cavity, 2, canvas_.size());  // 2 px: the anti-aliased edge
        if (!r.empty()) {
            cv::Mat layer = layer_(r), mask = mask_(r);
            layer.setTo(scalar(look_.mouth));
            const cv::Point off(r.x * static_cast<int>(kOne), r.y * static_cast<int>(kOne));
            const auto shifted = [&](const Poly& q) {
                std::vector<cv::Point> f = fixedPoint(q);
                for (auto& v : f) v -= off;
                return f;
            };
            // Upper teeth show along the upper lip: 30 % of the gap, at most
            // 4.5 px, so a wide mouth shows a band of teeth, not a wall.
            const double teethH = std::min(0.3 * gap, 4.5);
            Poly teethLow = innerUpper;
            for (auto& v : teethLow) v.y += teethH;
            cv::fillPoly(layer, std::vector<std::vector<cv::Point>>{shifted(concat(innerUpper, teethLow, true))},
                         scalar(look_.teeth), cv::LINE_AA, kShift);
            // Tongue: the upper half of an ellipse low in the opening, centred
            // 15 % of the gap above the lower lip's middle, half-axes 30 % of
            // the inner mouth width and 22 % of the gap.
            const double mw = p(64, 0) - p(60, 0);
            const cv::Point2d tc = pt(p, 66) + cv::Point2d(0.0, -0.15 * gap);
            cv::ellipse(layer, fixedPoint(tc) - off,
                        cv::Size(static_cast<int>(0.3 * mw * kOne), static_cast<int>(0.22 * gap * kOne)), 0, 180, 360,
                        scalar(look_.tongue), cv::FILLED, cv::LINE_AA, kShift);
            mask.setTo(0);
            cv::fillPoly(mask, std::vector<std::vector<cv::Point>>{shifted(cavity)}, cv::Scalar(255), cv::LINE_AA, kShift);
            cv::Mat dst = canvas_(r);
            for (int y = 0; y < r.height; ++y) {
                const uchar* m = mask.ptr<uchar>(y);
                const cv::Vec3b* l = layer.ptr<cv::Vec3b>(y);
                cv::Vec3b* d = dst.ptr<cv::Vec3b>(y);
                for (int x = 0; x < r.width; ++x) {
                    if (!m[x]) continue;
                    const int a = m[x];
                    // Integer blend by coverage a/255; + 127 rounds to nearest.
                    for (int k = 0; k < 3; ++k) d[x][k] = static_cast<uchar>((l[x][k] * a + d[x][k] * (255 - a) + 127) / 255);
                }
            }
        }
    }
    // The seam between the lips stays visible when closed: a 1 px line at
    // 62 % of the upper lip's colour.
    cv::polylines(canvas_, std::vector<std::vector<cv::Point>>{fixedPoint(innerUpper)}, false,
                  scalar(look_.lipUpper, 0.62), 1, cv::LINE_AA, kShift);
}

void FaceRenderer::finish(const FrameLighting& light, std::uint64_t noiseSeed, cv::Mat& out)
{
    out.create(canvas_.size(), CV_8UC3);
    const bool noisy = opt_.noiseSigma > 0.0;
    if (noisy) {
        cv::RNG rng(noiseSeed);
        rng.fill(noise_, cv::RNG::NORMAL, 0.0, opt_.noiseSigma);
    }
    // Lighting gradients are relative to the frame centre, u, v in [-1, 1]
    // (face_renderer.hpp, FrameLighting).
    const float hw = 0.5f * canvas_.cols, hh = 0.5f * canvas_.rows;
    for (int y = 0; y < canvas_.rows; ++y) {
        const cv::Vec3b* s = canvas_.ptr<cv::Vec3b>(y);
        const float* sh = shade_.ptr<float>(y);
        const cv::Vec3f* n = noise_.ptr<cv::Vec3f>(y);
        cv::Vec3b* d = out.ptr<cv::Vec3b>(y);
        const float rowGain = static_cast<float>(light.gain * (1.0 + light.gradY * (y - hh) / hh));
        for (int x = 0; x < canvas_.cols; ++x) {
            const float g = (rowGain + static_cast<float>(light.gain * light.gradX) * (x - hw) / hw) * (1.0f - sh[x]);
            for (int k = 0; k < 3; ++k)
                d[x][k] = cv::saturate_cast<uchar>(s[x][k] * g + (noisy ? n[x][k] : 0.0f));
        }
    }
}

}  // namespace hf::synthetic
