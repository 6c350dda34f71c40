#include "hierface/gst/params_caps.hpp"

#include "hierface/core/text.hpp"

#include <climits>
#include <cstdint>
#include <cstdlib>
#include <numeric>
#include <set>

namespace hf::gst {

namespace {

bool validNodes(const std::vector<ParamsNode>& nodes)
{
    if (nodes.empty()) return false;
    std::set<std::string> seen;
    long total = 0;
    for (const auto& n : nodes) {
        if (n.name.empty() || n.name.find_first_of(", ") != std::string::npos || n.dims < 1) return false;
        if (!seen.insert(n.name).second) return false;
        total += n.dims;
    }
    return total <= INT_MAX;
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
    g_return_val_if_fail(validNodes(format.nodes) && format.rateNum > 0 && format.rateDen > 0, nullptr);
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

bool parseParamsCaps(const GstCaps* caps, ParamsFormat& format)
{
    if (!caps || !gst_caps_is_fixed(caps)) return false;
    const GstStructure* s = gst_caps_get_structure(caps, 0);
    if (!gst_structure_has_name(s, HF_PARAMS_MEDIA_TYPE)) return false;
    const char* names = gst_structure_get_string(s, "nodes");
    const char* dimsList = gst_structure_get_string(s, "node-dims");
    int dims = 0;
    if (!names || !dimsList || !gst_structure_get_int(s, "dims", &dims)) return false;
    ParamsFormat f;
    if (!gst_structure_get_fraction(s, "rate", &f.rateNum, &f.rateDen) || f.rateNum <= 0 || f.rateDen <= 0)
        return false;
    const auto n = hf::splitCommas(names), d = hf::splitCommas(dimsList);
    if (n.size() != d.size()) return false;
    for (size_t i = 0; i < n.size(); ++i) {
        char* end = nullptr;
        const long v = std::strtol(d[i].c_str(), &end, 10);
        if (d[i].empty() || *end != '\0' || v < 1 || v > INT_MAX) return false;
        f.nodes.push_back({n[i], int(v)});
    }
    if (!validNodes(f.nodes) || f.dims() != dims) return false;
    if (const char* id = gst_structure_get_string(s, "model-id")) f.modelId = id;
    format = f;
    return true;
}

}  // namespace hf::gst
