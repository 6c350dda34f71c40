#include "hierface/gst/params_caps.hpp"

#include "hierface/core/text.hpp"

#include <climits>
#include <cstdint>
#include <cstdlib>
#include <numeric>
#include <set>

namespace hf::gst {

namespace {

// What is wrong with a node list, "" when nothing is.
std::string nodesProblem(const std::vector<ParamsNode>& nodes)
{
    if (nodes.empty()) return "there are no nodes";
    std::set<std::string> seen;
    long total = 0;
    for (const auto& n : nodes) {
        if (n.name.empty()) return "a node name is empty";
        if (n.name.find_first_of(", ") != std::string::npos) return "the node name \"" + n.name + "\" holds a comma or space";
        if (n.dims < 1) return "node " + n.name + " has " + std::to_string(n.dims) + " dims (at least 1)";
        if (!seen.insert(n.name).second) return "node " + n.name + " is named twice";
        total += n.dims;
    }
    return total <= INT_MAX ? std::string() : "the node dims add up to more than " + std::to_string(INT_MAX);
}

// Sets *why (when asked) and returns false, for parseParamsCaps.
bool refuse(std::string* why, const std::string& reason)
{
    if (why) *why = reason;
    return false;
}

}  // namespace

int ParamsFormat::dims() const
{
    int d = 0;
    for (const auto& n : nodes) d += n.dims;
    return d;
}

int ParamsFormat::offset(const std::string& node) const
{
    int o = 0;
    for (const auto& n : nodes) {
        if (n.name == node) return o;
        o += n.dims;
    }
    return -1;
}

bool ParamsFormat::operator==(const ParamsFormat& o) const
{
    return nodes == o.nodes && std::int64_t(rateNum) * o.rateDen == std::int64_t(o.rateNum) * rateDen &&
           modelId == o.modelId;
}

GstCaps* makeParamsCaps(const ParamsFormat& format)
{
    g_return_val_if_fail(nodesProblem(format.nodes).empty() && format.rateNum > 0 && format.rateDen > 0, nullptr);
    std::string names, dims;
    for (const auto& n : format.nodes) {
        names += (names.empty() ? "" : ",") + n.name;
        dims += (dims.empty() ? "" : ",") + std::to_string(n.dims);
    }
    GstCaps* caps = gst_caps_new_simple(HF_PARAMS_MEDIA_TYPE,  //
        "nodes", G_TYPE_STRING, names.c_str(),                 //
        "node-dims", G_TYPE_STRING, dims.c_str(),              //
        "dims", G_TYPE_INT, format.dims(),                     //
        "rate", GST_TYPE_FRACTION, format.rateNum, format.rateDen, nullptr);
    if (!format.modelId.empty())
        gst_caps_set_simple(caps, "model-id", G_TYPE_STRING, format.modelId.c_str(), nullptr);
    return caps;
}

bool parseParamsCaps(const GstCaps* caps, ParamsFormat& format, std::string* why)
{
    if (!caps || gst_caps_is_empty(caps)) return refuse(why, "there are no caps");
    if (!gst_caps_is_fixed(caps)) return refuse(why, "the caps are not fixed");
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    if (!gst_structure_has_name(s, HF_PARAMS_MEDIA_TYPE))
        return refuse(why, std::string("the media type is ") + gst_structure_get_name(s) + ", not " HF_PARAMS_MEDIA_TYPE);
    const char* names = gst_structure_get_string(s, "nodes");
    const char* dimsList = gst_structure_get_string(s, "node-dims");
    int dims = 0;
    if (!names) return refuse(why, "the string field nodes is missing");
    if (!dimsList) return refuse(why, "the string field node-dims is missing");
    if (!gst_structure_get_int(s, "dims", &dims)) return refuse(why, "the int field dims is missing");
    ParamsFormat f;
    if (!gst_structure_get_fraction(s, "rate", &f.rateNum, &f.rateDen))
        return refuse(why, "the fraction field rate is missing");
    if (f.rateNum <= 0 || f.rateDen <= 0)
        return refuse(why, "rate " + std::to_string(f.rateNum) + "/" + std::to_string(f.rateDen) + " is not positive");
    const auto n = hf::splitCommas(names), d = hf::splitCommas(dimsList);
    if (n.size() != d.size())
        return refuse(why, "nodes \"" + std::string(names) + "\" names " + std::to_string(n.size()) + " nodes but node-dims \"" +
                               dimsList + "\" gives " + std::to_string(d.size()) + " lengths");
    for (size_t i = 0; i < n.size(); ++i) {
        char* end = nullptr;
        const long v = std::strtol(d[i].c_str(), &end, 10);
        if (d[i].empty() || *end != '\0' || v < 1 || v > INT_MAX)
            return refuse(why, "node-dims entry \"" + d[i] + "\" of node " + n[i] + " is not a whole number of at least 1");
        f.nodes.push_back({n[i], int(v)});
    }
    if (const std::string problem = nodesProblem(f.nodes); !problem.empty()) return refuse(why, problem);
    if (f.dims() != dims)
        return refuse(why, "dims is " + std::to_string(dims) + " but node-dims \"" + dimsList + "\" add up to " +
                               std::to_string(f.dims()));
    if (const char* id = gst_structure_get_string(s, "model-id")) f.modelId = id;
    format = f;
    return true;
}

}  // namespace hf::gst
