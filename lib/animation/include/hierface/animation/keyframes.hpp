// Keyframe animation of sub-facial nodes (thesis §10; docs/method.md §10):
// keys (time s, value in s.d.) per node and mode, interpolated in between,
// plus presets (keyframe_presets.hpp) and automatic blinking
// (blink_schedule.hpp). Evaluating at time t gives every target's
// appearance parameters c = value × s.d. per mode (modes and nodes without
// keys are 0, the node's mean).
//
// Interpolation per track: Linear (the thesis) or Smooth = cubic Hermite
// with zero tangents at every key (smoothstep v = a + (b − a)·s²(3 − 2s)):
// it eases in and out of each key, passes through the keys and never
// overshoots them, so limits hold between keys too. Before the first key a
// track holds the first value, after the last key the last value.
//
// Limits (Table 10.1): every value is limited to ±limit s.d. (default
// kParamLimitSd, param_limit.hpp).
// Values beyond it are CLAMPED, and a warning naming the key's origin
// (FILE:LINE) is recorded in warnings(): the thesis itself shows that
// 4.7 s.d. brows are plausible, so we keep the animation running.
//
// Presets expand to keys on the (node, mode) their meaning selects. A
// preset's span [time, end] must not contain another key or overlap another
// preset on the same track (that would silently bend one of them), which is
// an error naming both origins.
//
// Auto-blink is combined with the eye tracks' own values in the closing
// direction u = −sign·value: with f ∈ [0, 1] the blink's progress (closure /
// amount) and A its closed value, u' = u + max(0, A − u)·f. A blink during a
// wide eye still closes fully and returns to wide, a blink during
// eyes-closed changes nothing, and outside blinks the keys are untouched.
//
// The file format (JSON) is documented in docs/file-formats.md
// ("Keyframe files"); loadKeyframes/parseKeyframes read it.
//
// Thread safety: a Keyframes object is not reentrant (evaluation extends the
// blink schedule's cache); use one per thread.
#pragma once

#include "hierface/animation/blink_schedule.hpp"
#include "hierface/animation/keyframe_presets.hpp"
#include "hierface/animation/keyframe_target.hpp"
#include "hierface/animation/param_limit.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace hf::animation {

enum class Interpolation { Linear, Smooth };
const char* interpolationName(Interpolation i);             // "linear" | "smooth"
Interpolation parseInterpolation(const std::string& name);  // hf::InvalidArgument otherwise

struct Key {
    double time = 0.0;   // s
    double value = 0.0;  // s.d. of the track's mode
    std::string origin;  // "FILE:LINE" (or a caller's label) for messages; may be empty
};

struct KeyTrack {
    int target = -1;  // index into Keyframes::targets()
    int mode = 0;
    Interpolation interpolation = Interpolation::Linear;
    std::vector<Key> keys;  // strictly increasing times

    // Interpolated value (s.d.) at t. Requires keys non-empty.
    double valueAt(double t) const;
};

struct KeyframeOptions {
    double limit = kParamLimitSd;       // |value| bound in s.d. (Table 10.1)
    Interpolation interpolation = Interpolation::Linear;  // for new tracks
    // Presets, auto-blink and tracks naming a node the targets lack are
    // skipped with a warning instead of throwing.
    bool ignoreMissingNodes = false;
};

class Keyframes {
public:
    Keyframes() = default;
    // Requires every target to pass validateTarget and names to be unique
    // (else hf::InvalidArgument).
    explicit Keyframes(std::vector<KeyframeTarget> targets, KeyframeOptions options = {});

    // Building. `origin` labels errors and warnings ("blink.json:12").
    // Each throws hf::InvalidArgument "ORIGIN: <sentence>" when the node is
    // unknown (unless ignoreMissingNodes: then it warns and does nothing),
    // the mode is out of range, a time is negative or not finite, a key's
    // time equals another key's on its track, a key falls inside a preset's
    // span, or a preset's span contains a key or overlaps another preset.
    // Keys may be added in any order (they are kept sorted).
    void addKey(const std::string& node, int mode, double time, double value, const std::string& origin = "");
    void setInterpolation(const std::string& node, int mode, Interpolation interpolation,
                          const std::string& origin = "");
    void addPreset(const PresetEvent& event, const std::string& origin = "");
    // Enables/changes automatic blinking of eye_l and eye_r (their eye-open
    // meanings). Throws as validate(options), or when enabled and either eye
    // node or its eye-open meaning is missing (unless ignoreMissingNodes:
    // then only the eyes present blink).
    void setAutoBlink(const AutoBlinkOptions& options, const std::string& origin = "");

    const std::vector<KeyframeTarget>& targets() const { return targets_; }
    const KeyframeOptions& options() const { return opt_; }
    const std::vector<KeyTrack>& tracks() const { return tracks_; }
    const AutoBlinkOptions& autoBlink() const { return blink_.options(); }
    const std::vector<int>& blinkTargets() const { return blinkTargets_; }
    const std::vector<std::string>& warnings() const { return warnings_; }
    int find(const std::string& node) const;  // -1 when absent

    // Time of the last key over all tracks (0 when there are none).
    double lastKeyTime() const;
    bool hasKeys() const { return !tracks_.empty(); }
    // Targets with keys or auto-blink, ascending.
    std::vector<int> animatedTargets() const;

    // Value in s.d. of (target, mode) at t, including auto-blink.
    double value(int target, int mode, double t);
    // c of every target at t: c[i] has targets()[i].modes entries.
    // Reuses c's storage when sizes match.
    void evaluate(double t, std::vector<Eigen::VectorXd>& c);
    // c of one target at t.
    Eigen::VectorXd evaluate(int target, double t);

private:
    KeyTrack& track(int target, int mode);
    int trackIndex(int target, int mode) const;
    int resolveNode(const std::string& node, const std::string& origin, const char* what);
    void warn(const std::string& origin, const std::string& msg);

    std::vector<KeyframeTarget> targets_;
    KeyframeOptions opt_;
    std::vector<KeyTrack> tracks_;
    struct Span {
        int track;
        double begin, end;
        std::string origin;
    };
    std::vector<Span> presetSpans_;
    BlinkSchedule blink_;
    std::vector<int> blinkTargets_;
    std::vector<std::string> warnings_;
};

// Parses a keyframe file's text. `name` is the file name used in messages.
// Throws hf::FormatError "NAME:LINE: <path>: <sentence>" for invalid JSON, a
// wrong magic/version, unknown fields, wrong types, unknown nodes/modes/
// presets, unsorted times and colliding presets (LINE is the line of the
// offending JSON value, path its JSON path such as "tracks[0].keys[3]").
// Clamped values are warnings with the same prefix.
Keyframes parseKeyframes(const std::string& text, const std::string& name, std::vector<KeyframeTarget> targets,
                         const KeyframeOptions& options = {});
// Reads a file (hf::IoError when unreadable), then as parseKeyframes.
Keyframes loadKeyframes(const std::string& path, std::vector<KeyframeTarget> targets,
                        const KeyframeOptions& options = {});
// The keyframes of `path` (empty: no file, nothing keyed) with blinking
// overridden as an element property or command-line option does: `blink`
// turns automatic blinking on (a file's own auto-blink stays on either way)
// and `seed` >= 0 replaces its seed; `origin` names the override in
// messages. Errors as loadKeyframes.
Keyframes openKeyframes(const std::string& path, std::vector<KeyframeTarget> targets, const KeyframeOptions& options,
                        bool blink, std::int64_t seed, const std::string& origin);

}  // namespace hf::animation
