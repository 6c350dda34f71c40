// The whole hierarchical model of one speaker (docs/method.md §5): the node
// layout, one NodeModel per node, and which training frames the per-frame
// tables (LUT rows, training parameters) belong to. Stored in the model
// container (lib/io) under /layout, /corpus and /nodes/<name>; /speech,
// /tracker and /synth live in the same file and are kept when the
// appearance part is rewritten.
//
// Thread safety: immutable after build/load; const methods are reentrant.
#pragma once

#include "hierface/model/node_model.hpp"
#include "hierface/texture/layout.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace hf::model {

constexpr int kAppearanceFormatVersion = 1;  // of the /nodes + /corpus layout

struct CorpusSummary {
    std::vector<std::string> clipIds;   // training clips, in build order
    std::vector<int> clipFrames;        // frames read per clip
    std::int64_t framesUsed = 0;        // frames in the model (LUT rows)
    std::int64_t framesSkipped = 0;     // no face, bad shape or unreadable
    int width = 0, height = 0;          // training frame size
    double fps = 25.0;
    // Per LUT row r: which clip and frame it came from.
    std::vector<int> frameClip;
    std::vector<int> frameIndex;
};

class SpeakerModel {
public:
    texture::Layout layout;
    std::string layoutText;            // as parsed (stored verbatim)
    std::vector<NodeModel> nodes;      // layout order: nodes[0] is the root
    CorpusSummary corpus;
    double energy = 0.98;              // variance kept per model
    // How the training frames were read into the shape-free frames (and so
    // how a frame should be read to analyse it the same way). Files from
    // before the attribute existed were sampled bilinearly.
    shape::Interpolation sampling = shape::Interpolation::Bilinear;

    int find(const std::string& name) const;              // -1 when absent
    const NodeModel& node(const std::string& name) const; // hf::InvalidArgument when absent

    // Writes /layout, /corpus, /nodes into `writer` (replacing them).
    void save(io::ModelWriter& writer) const;
    // Reads a model file. Throws hf::IoError / hf::FormatError naming the
    // file and the group that is missing or inconsistent.
    static SpeakerModel load(const std::string& path);
    static SpeakerModel load(const io::ModelReader& reader);
};

// The appearance part of a model file, shared read-only, for everything that
// draws or analyses with it (the command line, the re-dub job). Throws
// hf::IoError when the file is missing or unreadable and hf::FormatError when
// it is not a hierface model or has no /nodes (not built yet), with a
// sentence that says what to do.
std::shared_ptr<const SpeakerModel> loadAppearanceModel(const std::string& path);

}  // namespace hf::model
