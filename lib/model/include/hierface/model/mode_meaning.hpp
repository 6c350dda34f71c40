// What an appearance mode of a node does, found at build time (docs/method.md
// §5): each mode's parameter over the training frames is correlated with a
// measured feature (eyelid gap for eyes; for brows the distance from the
// brow's mean point to the midpoint of the eye corners, which a blink does
// not move; inner-lip gap for mouths); the best-correlated mode and the sign that increases
// the feature are stored, so keyframes can say "blink" rather than "eye
// mode 2 at +2.4".
//
// Thread safety: value types and free functions; reentrant.
#pragma once

#include "hierface/core/landmark_scheme.hpp"

#include <string>
#include <vector>

namespace hf::model {

// The features a mode can drive. "open" for an eye = eyelid gap, for a
// mouth = lip gap; "raise" for a brow = brow-to-eye distance.
enum class Feature { EyeOpen, BrowRaise, MouthOpen };

const char* featureName(Feature f);          // "eye-open", "brow-raise", "mouth-open"
Feature parseFeature(const std::string& s);  // inverse; hf::InvalidArgument otherwise

struct ModeMeaning {
    Feature feature = Feature::EyeOpen;
    int mode = 0;          // index into the node's c
    int sign = 1;          // +1: increasing c[mode] increases the feature
    double correlation = 0.0;  // Pearson r of sign·c[mode] with the feature (> 0)
};

// Which features a node's points can measure (an eye node: EyeOpen when it
// holds all six points of one eye, ...). Point indices are iBUG-68.
std::vector<Feature> measurableFeatures(const std::vector<int>& nodePoints);

// The feature measured on one frame's landmarks, in pixels. `nodePoints`
// picks the side for eyes and brows (left = points 36–41 / 17–21).
// Requires the feature to be measurable for the node.
double measureFeature(Feature f, const std::vector<int>& nodePoints, const Landmarks& p);

}  // namespace hf::model
