// Named eye and brow behaviours (thesis §10.1–10.2, Table 10.1) expanded
// into keys at a given time. A preset names nodes by the model-1 layout
// (eye_l, eye_r, brow_l, brow_r; "left" = the layout's "_l" = image left)
// and a feature; the node's ModeMeaning then picks the mode and the sign,
// so "blink" drives the eye-open mode towards closed whichever way the
// model happened to orient it.
//
// Every preset is a ramp shape in one feature direction:
//   value 0 at `time`, linear (or smooth) ramp to the peak over `onset`,
//   held for `hold`, back to 0 over `offset`.
// Defaults (seconds; 25 fps frames in brackets; amounts in s.d.):
//   blink, wink-left, wink-right   close 3.0, onset 0.12 [3], hold 0, offset 0.28 [7]
//   eyes-closed                    close 3.0, onset 0.12, hold `duration` (0.40 [10]), offset 0.28
//   brow-raise, brow-lower,
//   brow-{raise,lower}-{left,right} 2.5, onset 0.24 [6], hold `duration` (1.0), offset 0.40 [10]
//   eye-widen                      open 2.0, onset 0.24, hold `duration` (1.0), offset 0.40
//   eye-narrow                     close 1.5, onset 0.24, hold `duration` (1.0), offset 0.40
// The eye presets all use the node's eye-open meaning (the one eye feature
// the builder measures): widen opens past neutral, narrow closes part way.
//
// Thread safety: value types and free functions; reentrant.
#pragma once

#include "hierface/model/mode_meaning.hpp"

#include <string>
#include <vector>

namespace hf::animation {

enum class Preset {
    Blink, WinkLeft, WinkRight, EyesClosed,
    BrowRaise, BrowLower, BrowRaiseLeft, BrowRaiseRight, BrowLowerLeft, BrowLowerRight,
    EyeWiden, EyeNarrow,
};

const char* presetName(Preset p);            // "blink", "wink-left", ...
Preset parsePreset(const std::string& name); // inverse; hf::InvalidArgument listing the names
std::vector<std::string> presetNames();

// One use of a preset. Negative duration/amount/onset/offset = the
// preset's default (above).
struct PresetEvent {
    Preset preset = Preset::Blink;
    double time = 0.0;       // s, start of the onset
    double duration = -1.0;  // s, hold at the peak (blink and winks: must stay default or 0)
    double amount = -1.0;    // s.d., peak magnitude in the preset's direction (> 0)
    double onset = -1.0;     // s, > 0
    double offset = -1.0;    // s, > 0
};

// A preset with its defaults filled in.
struct PresetShape {
    std::vector<std::string> nodes;  // nodes driven, e.g. {"eye_l", "eye_r"}
    model::Feature feature = model::Feature::EyeOpen;
    int direction = -1;              // +1 increases the feature, -1 decreases it
    double amount = 0, onset = 0, hold = 0, offset = 0;

    double end(double start) const { return start + onset + hold + offset; }
};

// Resolves defaults. Throws hf::InvalidArgument (naming the preset) for a
// negative time, a non-positive amount/onset/offset given explicitly, or a
// duration on blink/wink.
PresetShape presetShape(const PresetEvent& e);

}  // namespace hf::animation
