// libFuzzer target: opening a damaged or foreign model file and reading
// every dataset and attribute in it must end in hf::Error, never a crash.
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace {

void readAll(const hf::io::ModelReader& r, const std::string& group, int depth)
{
    if (depth > 8) return;
    for (const auto& name : r.children(group)) {
        const std::string path = (group == "/" ? "" : group) + "/" + name;
        try {
            r.readMatrix(path);
        } catch (const hf::Error&) {
        }
        try {
            r.readVector(path);
        } catch (const hf::Error&) {
        }
        try {
            r.readIntVector(path);
        } catch (const hf::Error&) {
        }
        // Tables may be mapped: touch every value so that a mapping past
        // the end of the file would fault here.
        try {
            const hf::io::FloatTable t = r.floatTable(path);
            volatile float sum = t.size() ? t.sum() : 0.0f;
            (void)sum;
        } catch (const hf::Error&) {
        }
        try {
            const hf::io::Int8Table t = r.int8Table(path);
            volatile int sum = t.size() ? t.cast<int>().sum() : 0;
            (void)sum;
        } catch (const hf::Error&) {
        }
        try {
            readAll(r, path, depth + 1);
        } catch (const hf::Error&) {
        }
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    static const std::string path = "/tmp/hf-fuzz-model-" + std::to_string(::getpid()) + ".hface";
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fwrite(data, 1, size, f);
        std::fclose(f);
    }
    try {
        hf::io::ModelReader r(path);
        readAll(r, "/", 0);
        (void)r.stringAttribute("/", "created");
    } catch (const hf::Error&) {
    }
    return 0;
}
