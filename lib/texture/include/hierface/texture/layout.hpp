// Node layouts of the hierarchical model (thesis §3.1, §4.6; docs/method.md §5):
// which iBUG-68 points each node models, its parent and its anchor points.
//
// Layouts are text files (data/layouts/model1.layout documents the format):
//   hierface-layout 1
//   node NAME            (NAME: letters, digits, '_'; unique)
//     parent NAME        (exactly one node, the root, has none)
//     points 17-21 36-41 0 1 27
//     anchors 0 1 27     (optional, subset of points)
//     virtual_forehead yes|no   (optional, root only)
//     animated yes|no           (optional; default yes, root no)
//     shape_over_children yes|no (optional; default no)
//   end
// '#' starts a comment; blank lines are ignored; parents may be defined after
// their children.
//
// Thread safety: value types and free functions; reentrant.
#pragma once

#include <string>
#include <vector>

namespace hf::texture {

struct LayoutNode {
    std::string name;
    int parent = -1;             // index into Layout::nodes, -1 for the root
    std::vector<int> children;   // indices into Layout::nodes, in file order
    std::vector<int> points;     // iBUG-68 indices in the order written, no repeats
    std::vector<int> anchors;    // subset of points
    bool virtualForehead = false;
    // Driven by parameters of its own (keyframes, speech). "Dumb" nodes
    // (the root, the lower face) are animated only through their children.
    // Default: yes, except for the root.
    bool animated = true;
    // In the shape merge a child's points normally override its parent's;
    // with this set the node's own displacement wins over its children's
    // (brows over eyes, docs/method.md §11).
    bool shapeOverChildren = false;
    int line = 0;                // line of the "node" directive
};

struct Layout {
    std::string source;           // file name or "builtin:model1"
    std::vector<LayoutNode> nodes;  // parents before children; nodes[0] is the root

    const LayoutNode& root() const { return nodes.front(); }
    // Index of the node called `name`, -1 if absent.
    int find(const std::string& name) const;
    // Throws hf::InvalidArgument naming the node when absent.
    const LayoutNode& node(const std::string& name) const;
};

// Parses layout text. `source` names it in messages.
// Ensures: one root; every parent exists; no cycles; node names unique; all
// indices in 0..67, none repeated in a node; anchors ⊂ points; every child
// point is a point of its parent; only the root has virtual_forehead yes.
// Throws hf::FormatError "SOURCE:LINE: <sentence>" for any violation.
Layout parseLayout(const std::string& text, const std::string& source);

// Reads and parses a file. Throws hf::IoError when unreadable, else as parseLayout.
Layout loadLayout(const std::string& path);

// The layouts shipped in data/layouts ("model1", "model2"), embedded in the
// library at build time. Throws hf::InvalidArgument for other names.
Layout builtinLayout(const std::string& name);
const std::string& builtinLayoutText(const std::string& name);

// "model1" / "model2" → builtin, anything else is read as a file path.
Layout resolveLayout(const std::string& nameOrPath);

}  // namespace hf::texture
