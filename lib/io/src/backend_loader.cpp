// Finds and loads the HDF5 back-end module (model_backend.hpp says why it
// is not part of libhierface itself).
#include "hierface/core/error.hpp"
#include "model_backend.hpp"

#include <dlfcn.h>

#include <string>

// Defined only when the back-end is compiled into the same binary
// (bench/run_fuzz.sh builds lib/io/src/*.cpp into one fuzzer); then it is
// used directly and no module is loaded.
extern "C" const hf::io::detail::Backend* hf_io_hdf5_backend() __attribute__((weak));

namespace hf::io::detail {

namespace {

constexpr const char* kModuleName = "libhierface-hdf5.so";

// The module is installed (and built) beside libhierface.so. When this
// library was found without a folder in its name, the dynamic loader's
// own search (rpath, ld.so.cache) finds the module the same way.
std::string modulePath()
{
    Dl_info self{};
    if (dladdr(reinterpret_cast<const void*>(&backend), &self) == 0 || !self.dli_fname) return kModuleName;
    const std::string lib = self.dli_fname;
    const auto slash = lib.rfind('/');
    return slash == std::string::npos ? std::string(kModuleName) : lib.substr(0, slash + 1) + kModuleName;
}

const Backend& checked(const Backend* b, const std::string& where)
{
    if (!b || b->interfaceVersion != kBackendInterface || !b->openReader || !b->createWriter || !b->updateWriter)
        throw IoError(where + ": the HDF5 model back-end is from another hierface build (reinstall hierface).");
    return *b;
}

const Backend& load()
{
    if (hf_io_hdf5_backend) return checked(hf_io_hdf5_backend(), "built-in back-end");
    const std::string path = modulePath();
    // Never closed: readers and writers it made may live until exit.
    void* module = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!module)  // dlerror() names the file
        throw IoError(std::string("cannot load hierface's HDF5 model back-end, needed to open model files: ") +
                      dlerror() + ".");
    using Entry = const Backend* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(module, "hf_io_hdf5_backend"));
    if (!entry) throw IoError(path + ": not hierface's HDF5 model back-end (no hf_io_hdf5_backend).");
    return checked(entry(), path);
}

}  // namespace

const Backend& backend()
{
    static const Backend& loaded = load();  // a failed load throws and is retried next time
    return loaded;
}

}  // namespace hf::io::detail
