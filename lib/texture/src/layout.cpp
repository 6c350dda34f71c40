#include "hierface/texture/layout.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/landmark_scheme.hpp"
#include "hierface/core/paths.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <sstream>

namespace hf::texture {

namespace detail {
extern const char* const kModel1LayoutText;
extern const char* const kModel2LayoutText;
}  // namespace detail

namespace {

constexpr const char* kMagic = "hierface-layout";
constexpr int kVersion = 1;

// A node as written, before parents are resolved.
struct RawNode {
    LayoutNode node;
    std::string parentName;
    int parentLine = 0, pointsLine = 0, anchorsLine = 0, foreheadLine = 0, animatedLine = 0, precedenceLine = 0;
};

class Parser {
public:
    explicit Parser(const std::string& source) : source_(source) {}

    [[noreturn]] void fail(int line, const std::string& msg) const
    {
        throw FormatError(source_ + ":" + std::to_string(line) + ": " + msg);
    }

    static bool validName(const std::string& s)
    {
        return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
            return std::isalnum(c) || c == '_';
        });
    }

    int parseIndex(const std::string& tok, int line) const
    {
        if (tok.empty() || !std::all_of(tok.begin(), tok.end(), [](unsigned char c) { return std::isdigit(c); }))
            fail(line, "'" + tok + "' is not a point index or range such as 17-21.");
        if (tok.size() > 3 || std::stoi(tok) >= kNumLandmarks)
            fail(line, "point index " + tok + " is outside the iBUG-68 scheme (0-67).");
        return std::stoi(tok);
    }

    // "17-21 36 40-41" → {17..21, 36, 40, 41}; rejects repeats.
    std::vector<int> parseList(std::istringstream& in, int line, const char* what) const
    {
        std::vector<int> out;
        std::string tok;
        while (in >> tok) {
            const auto dash = tok.find('-');
            int first, last;
            if (dash == std::string::npos) {
                first = last = parseIndex(tok, line);
            } else {
                first = parseIndex(tok.substr(0, dash), line);
                last = parseIndex(tok.substr(dash + 1), line);
                if (first > last) fail(line, "range " + tok + " runs backwards.");
            }
            for (int i = first; i <= last; ++i) {
                if (std::find(out.begin(), out.end(), i) != out.end())
                    fail(line, "point " + std::to_string(i) + " is listed twice in " + what + ".");
                out.push_back(i);
            }
        }
        if (out.empty()) fail(line, std::string(what) + " needs at least one point index.");
        return out;
    }

    Layout parse(const std::string& text)
    {
        std::istringstream lines(text);
        std::string raw;
        int lineNo = 0;
        bool haveHeader = false;
        RawNode* open = nullptr;
        std::vector<RawNode> nodes;
        std::map<std::string, int> byName;
        while (std::getline(lines, raw)) {
            ++lineNo;
            const auto hash = raw.find('#');
            std::istringstream in(hash == std::string::npos ? raw : raw.substr(0, hash));
            std::string key;
            if (!(in >> key)) continue;
            if (!haveHeader) {
                int version = 0;
                std::string rest;
                if (key != kMagic) fail(lineNo, "not a hierface layout (expected '" + std::string(kMagic) + " 1' first).");
                if (!(in >> version) || (in >> rest)) fail(lineNo, "the header needs one version number.");
                if (version != kVersion)
                    fail(lineNo, "layout format version " + std::to_string(version) + " is not supported (this build reads version 1).");
                haveHeader = true;
                continue;
            }
            if (key == "node") {
                std::string name, rest;
                if (open) fail(lineNo, "node '" + open->node.name + "' (line " + std::to_string(open->node.line) + ") is not closed with 'end'.");
                if (!(in >> name) || (in >> rest) || !validName(name))
                    fail(lineNo, "'node' needs one name made of letters, digits and '_'.");
                if (byName.count(name))
                    fail(lineNo, "node '" + name + "' is already defined on line " + std::to_string(nodes[byName[name]].node.line) + ".");
                byName[name] = static_cast<int>(nodes.size());
                nodes.emplace_back();
                open = &nodes.back();
                open->node.name = name;
                open->node.line = lineNo;
                continue;
            }
            if (!open) fail(lineNo, "'" + key + "' appears outside a node block.");
            if (key == "end") {
                std::string rest;
                if (in >> rest) fail(lineNo, "'end' takes no arguments.");
                if (open->pointsLine == 0) fail(open->node.line, "node '" + open->node.name + "' has no 'points' line.");
                open = nullptr;
            } else if (key == "parent") {
                std::string name, rest;
                if (open->parentLine) fail(lineNo, "node '" + open->node.name + "' has two 'parent' lines.");
                if (!(in >> name) || (in >> rest) || !validName(name)) fail(lineNo, "'parent' needs one node name.");
                open->parentName = name;
                open->parentLine = lineNo;
            } else if (key == "points") {
                if (open->pointsLine) fail(lineNo, "node '" + open->node.name + "' has two 'points' lines.");
                open->node.points = parseList(in, lineNo, "points");
                open->pointsLine = lineNo;
            } else if (key == "anchors") {
                if (open->anchorsLine) fail(lineNo, "node '" + open->node.name + "' has two 'anchors' lines.");
                open->node.anchors = parseList(in, lineNo, "anchors");
                open->anchorsLine = lineNo;
            } else if (key == "virtual_forehead") {
                std::string v, rest;
                if (!(in >> v) || (in >> rest) || (v != "yes" && v != "no"))
                    fail(lineNo, "'virtual_forehead' takes 'yes' or 'no'.");
                open->node.virtualForehead = v == "yes";
                open->foreheadLine = lineNo;
            } else if (key == "animated" || key == "shape_over_children") {
                std::string v, rest;
                if (!(in >> v) || (in >> rest) || (v != "yes" && v != "no"))
                    fail(lineNo, "'" + key + "' takes 'yes' or 'no'.");
                int& seen = key == "animated" ? open->animatedLine : open->precedenceLine;
                if (seen) fail(lineNo, "node '" + open->node.name + "' has two '" + key + "' lines.");
                seen = lineNo;
                (key == "animated" ? open->node.animated : open->node.shapeOverChildren) = v == "yes";
            } else {
                fail(lineNo, "unknown directive '" + key +
                                 "' (expected parent, points, anchors, virtual_forehead, animated, shape_over_children or end).");
            }
        }
        if (!haveHeader) fail(std::max(lineNo, 1), "empty file: not a hierface layout.");
        if (open) fail(open->node.line, "node '" + open->node.name + "' is not closed with 'end'.");
        if (nodes.empty()) fail(lineNo, "the layout defines no nodes.");
        return resolve(nodes, byName);
    }

    Layout resolve(std::vector<RawNode>& nodes, const std::map<std::string, int>& byName) const
    {
        const int count = static_cast<int>(nodes.size());
        std::vector<int> parent(count, -1);
        int root = -1;
        for (int i = 0; i < count; ++i) {
            RawNode& n = nodes[i];
            for (int a : n.node.anchors)
                if (std::find(n.node.points.begin(), n.node.points.end(), a) == n.node.points.end())
                    fail(n.anchorsLine, "anchor " + std::to_string(a) + " of node '" + n.node.name + "' is not one of its points.");
            if (n.parentName.empty()) {
                if (root >= 0)
                    fail(n.node.line, "node '" + n.node.name + "' has no parent, but '" + nodes[root].node.name +
                                          "' (line " + std::to_string(nodes[root].node.line) + ") is already the root.");
                root = i;
                continue;
            }
            const auto it = byName.find(n.parentName);
            if (it == byName.end()) fail(n.parentLine, "parent '" + n.parentName + "' of node '" + n.node.name + "' is not defined.");
            if (it->second == i) fail(n.parentLine, "node '" + n.node.name + "' is its own parent.");
            parent[i] = it->second;
        }
        // Walking up from any node must reach the root within `count` steps;
        // otherwise, after `count` steps the walk is inside a cycle.
        for (int i = 0; i < count; ++i) {
            int at = i;
            for (int steps = 0; steps < count && at >= 0; ++steps) at = parent[at];
            if (at < 0) continue;
            std::vector<int> cycle{at};
            for (int c = parent[at]; c != at; c = parent[c]) cycle.push_back(c);
            const int first = *std::min_element(cycle.begin(), cycle.end());
            std::string names;
            for (int c : cycle) names += (names.empty() ? "'" : ", '") + nodes[c].node.name + "'";
            fail(nodes[first].parentLine, "the parents of nodes " + names + " form a cycle.");
        }
        for (int i = 0; i < count; ++i) {
            const RawNode& n = nodes[i];
            if (i == root && n.animatedLine == 0) nodes[i].node.animated = false;  // the root is animated by its children
            if (n.node.virtualForehead && i != root)
                fail(n.foreheadLine, "only the root node may have virtual forehead points ('" + n.node.name + "' is not the root).");
            if (parent[i] < 0) continue;
            const std::vector<int>& pp = nodes[parent[i]].node.points;
            for (int p : n.node.points)
                if (std::find(pp.begin(), pp.end(), p) == pp.end())
                    fail(n.pointsLine, "point " + std::to_string(p) + " of node '" + n.node.name +
                                           "' is not in its parent '" + nodes[parent[i]].node.name + "'.");
        }
        // Breadth-first from the root (file order among siblings): parents precede children.
        Layout out;
        out.source = source_;
        std::vector<int> newIndex(count, -1), order{root};
        for (std::size_t k = 0; k < order.size(); ++k)
            for (int i = 0; i < count; ++i)
                if (parent[i] == order[k]) order.push_back(i);
        for (int k = 0; k < count; ++k) newIndex[order[k]] = k;
        for (int k = 0; k < count; ++k) {
            LayoutNode node = nodes[order[k]].node;
            node.parent = parent[order[k]] < 0 ? -1 : newIndex[parent[order[k]]];
            if (node.parent >= 0) out.nodes[node.parent].children.push_back(k);
            out.nodes.push_back(std::move(node));
        }
        return out;
    }

private:
    std::string source_;
};

}  // namespace

int Layout::find(const std::string& name) const
{
    for (std::size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].name == name) return static_cast<int>(i);
    return -1;
}

const LayoutNode& Layout::node(const std::string& name) const
{
    const int i = find(name);
    if (i < 0) throw InvalidArgument("Layout " + source + " has no node called '" + name + "'.");
    return nodes[i];
}

Layout parseLayout(const std::string& text, const std::string& source)
{
    return Parser(source).parse(text);
}

Layout loadLayout(const std::string& path) { return parseLayout(readTextFile(path), path); }

const std::string& builtinLayoutText(const std::string& name)
{
    static const std::string model1 = detail::kModel1LayoutText;
    static const std::string model2 = detail::kModel2LayoutText;
    if (name == "model1") return model1;
    if (name == "model2") return model2;
    throw InvalidArgument("There is no builtin layout called '" + name + "' (use model1 or model2).");
}

Layout builtinLayout(const std::string& name)
{
    return parseLayout(builtinLayoutText(name), "builtin:" + name);
}

Layout resolveLayout(const std::string& nameOrPath)
{
    if (nameOrPath == "model1" || nameOrPath == "model2") return builtinLayout(nameOrPath);
    return loadLayout(nameOrPath);
}

}  // namespace hf::texture
