#include "hierface/model/mode_meaning.hpp"

#include "hierface/core/enum_names.hpp"
#include "hierface/core/error.hpp"

#include <algorithm>

namespace hf::model {

namespace {

bool holds(const std::vector<int>& pts, int from, int to)
{
    for (int k = from; k <= to; ++k)
        if (std::find(pts.begin(), pts.end(), k) == pts.end()) return false;
    return true;
}

double dist(const Landmarks& p, int a, int b)
{
    return (p.row(a) - p.row(b)).norm();
}

Eigen::Vector2d meanOf(const Landmarks& p, int from, int to)
{
    return p.middleRows(from, to - from + 1).colwise().mean().transpose();
}

}  // namespace

namespace {
constexpr EnumName<Feature> kFeatureNames[] = {
    {Feature::EyeOpen, "eye-open"}, {Feature::BrowRaise, "brow-raise"}, {Feature::MouthOpen, "mouth-open"}};
}  // namespace

const char* featureName(Feature f)
{
    return enumName(kFeatureNames, f);
}

Feature parseFeature(const std::string& s)
{
    return parseEnum(kFeatureNames, s, "mode feature");
}

std::vector<Feature> measurableFeatures(const std::vector<int>& pts)
{
    // A node measures a feature only when it is "about" it: an eye node is
    // one that holds an eye but no brow, a brow node holds brow and eye.
    std::vector<Feature> out;
    const bool eyeL = holds(pts, 36, 41), eyeR = holds(pts, 42, 47);
    const bool browL = holds(pts, 17, 21), browR = holds(pts, 22, 26);
    const bool mouth = holds(pts, 60, 67);
    const bool both = (eyeL && eyeR) || (browL && browR);
    if (!both) {
        if ((eyeL && !browL) || (eyeR && !browR)) out.push_back(Feature::EyeOpen);
        if ((browL && eyeL) || (browR && eyeR)) out.push_back(Feature::BrowRaise);
    }
    if (mouth && !eyeL && !eyeR) out.push_back(Feature::MouthOpen);
    return out;
}

double measureFeature(Feature f, const std::vector<int>& pts, const Landmarks& p)
{
    const bool left = holds(pts, 36, 41);
    switch (f) {
    case Feature::EyeOpen:
        return left ? 0.5 * (dist(p, 37, 41) + dist(p, 38, 40)) : 0.5 * (dist(p, 43, 47) + dist(p, 44, 46));
    case Feature::BrowRaise: {
        // Measured to the eye's corners, not the mean of its six points: the
        // lids move in a blink and would make a blink look like a brow raise.
        const Eigen::Vector2d corners =
            left ? 0.5 * (p.row(36) + p.row(39)).transpose() : 0.5 * (p.row(42) + p.row(45)).transpose();
        return ((left ? meanOf(p, 17, 21) : meanOf(p, 22, 26)) - corners).norm();
    }
    case Feature::MouthOpen:
        return (dist(p, 61, 67) + dist(p, 62, 66) + dist(p, 63, 65)) / 3.0;
    }
    throw InvalidArgument("unknown feature.");
}

}  // namespace hf::model
