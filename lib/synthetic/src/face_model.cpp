#include "hierface/synthetic/face_model.hpp"

#include <algorithm>
#include <cmath>

namespace hf::synthetic {

namespace {

constexpr double kCx = 180.0;        // face centre line
constexpr double kMaxGap = 18.0;     // inner-lip gap at open = 1, pixels
constexpr double kMouthCy = 216.0;   // closed-lip line

double clamp(double v, double lo, double hi)
{
    return std::min(hi, std::max(lo, v));
}

void set(Landmarks& s, int i, double x, double y)
{
    s(i, 0) = x;
    s(i, 1) = y;
}

// Left half given, right half mirrored about the centre line.
void mirror(Landmarks& s, int from, int to)
{
    s(to, 0) = 2.0 * kCx - s(from, 0);
    s(to, 1) = s(from, 1);
}

Landmarks buildMean()
{
    Landmarks s;
    // Jaw: a superellipse from ear level (y 140) round the chin (y 250):
    // squarer than an ellipse, like a real jawline.
    for (int i = 0; i <= 16; ++i) {
        const double phi = M_PI * i / 16.0;
        const double c = std::cos(phi), sn = std::sin(phi);
        const double x = kCx - 73.0 * (c >= 0 ? 1.0 : -1.0) * std::pow(std::abs(c), 0.85);
        const double y = 140.0 + 110.0 * std::pow(sn, 0.9);
        set(s, i, x, y);
    }
    // Brows, outer (17) to inner (21) on the image-left side.
    set(s, 17, 125.0, 125.0);
    set(s, 18, 133.0, 118.5);
    set(s, 19, 143.5, 116.0);
    set(s, 20, 154.0, 116.5);
    set(s, 21, 164.0, 119.5);
    for (int k = 0; k < 5; ++k) mirror(s, 21 - k, 22 + k);
    // Nose bridge 27-30 and lower nose 31-35.
    set(s, 27, kCx, 143.0);
    set(s, 28, kCx, 156.0);
    set(s, 29, kCx, 169.0);
    set(s, 30, kCx, 182.0);
    set(s, 31, 167.0, 190.0);
    set(s, 32, 173.0, 192.5);
    set(s, 33, kCx, 194.0);
    mirror(s, 32, 34);
    mirror(s, 31, 35);
    // Image-left eye: 36 outer corner, 37-38 upper lid, 39 inner corner,
    // 40-41 lower lid.
    set(s, 36, 133.0, 143.5);
    set(s, 37, 140.5, 138.0);
    set(s, 38, 150.5, 137.8);
    set(s, 39, 159.0, 144.0);
    set(s, 40, 150.5, 147.6);
    set(s, 41, 140.5, 147.4);
    // Image-right eye mirrors it: 42 inner, 45 outer.
    mirror(s, 39, 42);
    mirror(s, 38, 43);
    mirror(s, 37, 44);
    mirror(s, 36, 45);
    mirror(s, 41, 46);
    mirror(s, 40, 47);
    // Outer lip, 48 left corner clockwise on screen.
    set(s, 48, 156.0, kMouthCy);
    set(s, 49, 164.0, 211.0);
    set(s, 50, 172.5, 208.0);
    set(s, 51, kCx, 209.5);
    mirror(s, 50, 52);
    mirror(s, 49, 53);
    mirror(s, 48, 54);
    set(s, 55, 196.0, 222.0);
    set(s, 56, 188.0, 225.5);
    set(s, 57, kCx, 226.5);
    mirror(s, 56, 58);
    mirror(s, 55, 59);
    // Inner lip: closed, upper (61-63) and lower (65-67) coincide.
    set(s, 60, 160.5, kMouthCy);
    set(s, 61, 170.0, kMouthCy);
    set(s, 62, kCx, kMouthCy + 0.3);
    set(s, 63, 190.0, kMouthCy);
    mirror(s, 60, 64);
    set(s, 65, 190.0, kMouthCy);
    set(s, 66, kCx, kMouthCy + 0.3);
    set(s, 67, 170.0, kMouthCy);
    return s;
}

}  // namespace

FaceModel::FaceModel() : mean_(buildMean()), pivot_(kCx, 180.0)
{
    // Forehead: from above the right ear (point 16) over the crown to
    // above the left ear, a half-ellipse 62 px above the ear line.
    const int n = 13;
    forehead_.resize(n, 2);
    const double x16 = mean_(16, 0), x0 = mean_(0, 0), y = mean_(0, 1);
    for (int k = 0; k < n; ++k) {
        const double t = M_PI * k / (n - 1);  // 0 = right, pi = left
        const double a = 0.5 * (x16 - x0) + 1.5;
        forehead_(k, 0) = kCx + a * std::cos(t);
        forehead_(k, 1) = y - 3.0 - 72.0 * std::pow(std::sin(t), 0.8);
    }
}

double FaceModel::jawDrop(double open)
{
    // The lower lip carries 75 % of the gap; the chin follows most of it.
    return 0.8 * 0.75 * kMaxGap * clamp(open, 0.0, 1.0);
}

Landmarks FaceModel::deform(const FaceParams& p) const
{
    Landmarks s = mean_;
    const double open = clamp(p.open, 0.0, 1.0);
    const double width = clamp(p.width, -1.0, 1.0);
    const double round = clamp(p.round, 0.0, 1.0);

    // Mouth: horizontal scale about the centre line (spread vs rounding),
    // rounding also pulls the inner corners in so the opening gets round.
    const double sx = (1.0 + 0.11 * width) * (1.0 - 0.25 * round);
    for (int i = 48; i <= 67; ++i) s(i, 0) = kCx + sx * (s(i, 0) - kCx);
    const double cornerIn = 4.0 * round * (0.3 + 0.7 * open);
    s(60, 0) += cornerIn;
    s(64, 0) -= cornerIn;

    const double gap = kMaxGap * open;
    const double up = 0.25 * gap, down = 0.75 * gap;
    const double protrude = 1.6 * round;  // rounded lips show more red
    // Upper lip rises, most in the middle.
    const double upperInner[3] = {0.85, 1.0, 0.85};
    for (int k = 0; k < 3; ++k) s(61 + k, 1) -= up * upperInner[k];
    for (int i = 49; i <= 53; ++i) {
        const double w = (i == 49 || i == 53) ? 0.55 : 0.7;
        s(i, 1) -= w * up + protrude * (i == 49 || i == 53 ? 0.5 : 1.0);
    }
    // Lower lip drops with the jaw.
    const double lowerInner[3] = {0.85, 1.0, 0.85};  // 65, 66, 67
    for (int k = 0; k < 3; ++k) s(65 + k, 1) += down * lowerInner[k];
    for (int i = 55; i <= 59; ++i) {
        const double w = (i == 55 || i == 59) ? 0.8 : 0.95;
        s(i, 1) += w * down + protrude * (i == 55 || i == 59 ? 0.5 : 1.0);
    }
    // Corners drop a little and move in as the jaw opens.
    for (int i : {48, 54, 60, 64}) {
        s(i, 1) += 0.3 * down;
        s(i, 0) += (s(i, 0) < kCx ? 1.0 : -1.0) * 0.08 * gap;
    }
    // Jaw: points 3..13 follow the chin, tapering towards the ears.
    const double drop = jawDrop(open);
    for (int i = 0; i <= 16; ++i) {
        const double d = std::abs(i - 8) / 8.0;
        const double w = std::pow(std::max(0.0, std::cos(d * M_PI / 2.0)), 1.6);
        s(i, 1) += drop * w;
    }

    // Eyes: the upper lid (37, 38 / 43, 44) comes down onto the lower lid,
    // which rises slightly.
    const int upper[2][2] = {{37, 38}, {44, 43}};
    const int lower[2][2] = {{41, 40}, {46, 47}};
    for (int e = 0; e < 2; ++e) {
        const double c = clamp(p.eyeClose[e], 0.0, 1.0);
        for (int k = 0; k < 2; ++k) {
            const int u = upper[e][k], l = lower[e][k];
            s(l, 1) -= 0.8 * c;
            const double shut = s(l, 1) - 0.3;
            s(u, 1) += c * (shut - s(u, 1));
        }
    }
    // Brows: inner ends rise a little more than the outer ones.
    for (int side = 0; side < 2; ++side) {
        const double b = clamp(p.browRaise[side], -0.5, 1.0);
        for (int k = 0; k < 5; ++k) {
            const int i = side == 0 ? 17 + k : 26 - k;  // outer -> inner
            s(i, 1) -= 7.0 * b * (0.85 + 0.065 * k);
        }
    }
    return s;
}

Eigen::Matrix<double, 2, 3> FaceModel::poseMatrix(const FacePose& pose) const
{
    const double a = pose.rotDeg * M_PI / 180.0;
    Eigen::Matrix2d r;
    r << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
    Eigen::Matrix<double, 2, 3> m;
    m.leftCols<2>() = r;
    m.col(2) = pivot_ - r * pivot_ + Eigen::Vector2d(pose.tx, pose.ty);
    return m;
}

Eigen::Matrix<double, Eigen::Dynamic, 2> transformPoints(const Eigen::Matrix<double, 2, 3>& a,
                                                          const Eigen::Matrix<double, Eigen::Dynamic, 2>& pts)
{
    Eigen::Matrix<double, Eigen::Dynamic, 2> out(pts.rows(), 2);
    out = (pts * a.leftCols<2>().transpose()).rowwise() + a.col(2).transpose();
    return out;
}

Landmarks FaceModel::shape(const FaceParams& p) const
{
    const Landmarks d = deform(p);
    const Eigen::Matrix<double, 2, 3> m = poseMatrix(p.pose);
    Landmarks out = (d * m.leftCols<2>().transpose()).rowwise() + m.col(2).transpose();
    return out;
}

}  // namespace hf::synthetic
