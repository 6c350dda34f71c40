#include "feature_output.hpp"

#include "hierface/core/paths.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace hf::cli {

std::vector<std::string> featureColumnNames(int dims, int numCeps, bool pcaFeatures)
{
    std::vector<std::string> names;
    for (int i = 0; i < dims; ++i) {
        if (pcaFeatures) {
            names.push_back("b" + std::to_string(i));
            continue;
        }
        const int block = numCeps > 0 ? i / numCeps : 0;
        const char* prefix = block == 0 ? "c" : block == 1 ? "d" : "dd";
        names.push_back(prefix + std::to_string(numCeps > 0 ? i % numCeps : i));
    }
    return names;
}

std::string featuresCsv(const Eigen::MatrixXf& f, double frameSeconds, const std::vector<std::string>& names)
{
    std::string out = "time";
    for (const auto& n : names) out += "," + n;
    out += '\n';
    char buf[48];
    for (Eigen::Index r = 0; r < f.rows(); ++r) {
        std::snprintf(buf, sizeof buf, "%.2f", r * frameSeconds);
        out += buf;
        for (Eigen::Index c = 0; c < f.cols(); ++c) {
            const float v = f(r, c);
            if (std::isfinite(v)) {
                std::snprintf(buf, sizeof buf, ",%.6g", v);
                out += buf;
            } else {
                out += ",nan";
            }
        }
        out += '\n';
    }
    return out;
}

std::string featuresNpy(const Eigen::MatrixXf& f)
{
    std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(f.rows()) +
                         ", " + std::to_string(f.cols()) + "), }";
    // magic(6) + version(2) + header length(2) + header + '\n', padded to 64.
    const size_t unpadded = 10 + header.size() + 1;
    header.append((64 - unpadded % 64) % 64, ' ');
    header += '\n';
    std::string out("\x93NUMPY\x01\x00", 8);
    const auto len = static_cast<std::uint16_t>(header.size());
    out += static_cast<char>(len & 0xff);
    out += static_cast<char>(len >> 8);
    out += header;
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = f;
    // x86-64 is little-endian, matching '<f4'.
    out.append(reinterpret_cast<const char*>(rm.data()), sizeof(float) * static_cast<size_t>(rm.size()));
    return out;
}

void writeFeatures(const std::string& path, const Eigen::MatrixXf& f, double frameSeconds,
                   const std::vector<std::string>& names)
{
    if (path == "-") {
        const std::string csv = featuresCsv(f, frameSeconds, names);
        std::fwrite(csv.data(), 1, csv.size(), stdout);
        return;
    }
    const bool npy = path.size() >= 4 && path.compare(path.size() - 4, 4, ".npy") == 0;
    writeTextAtomically(path, npy ? featuresNpy(f) : featuresCsv(f, frameSeconds, names));
}

}  // namespace hf::cli
