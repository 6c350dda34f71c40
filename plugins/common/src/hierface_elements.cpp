#include "hierface/gst/hierface_elements.hpp"

#include "hierface/core/error.hpp"
#include "hierface/gst/media_reader.hpp"

#include <gst/gst.h>

#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#ifndef HF_PLUGIN_INSTALL_DIR
#define HF_PLUGIN_INSTALL_DIR ""
#endif

namespace hf::gst {

namespace {

constexpr const char* kPluginFile = "libgsthierface.so";
constexpr const char* kElements[] = {"mfcc", "hmcmsynth", "hierrecon", "bgcompose"};

bool haveElements()
{
    for (const char* name : kElements) {
        GstElementFactory* f = gst_element_factory_find(name);
        if (!f) return false;
        gst_object_unref(f);
    }
    return true;
}

std::vector<std::string> candidates()
{
    std::vector<std::string> out;
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) out.push_back((exe.parent_path().parent_path() / "plugins" / kPluginFile).string());  // build tree
    if (*HF_PLUGIN_INSTALL_DIR) out.push_back(std::string(HF_PLUGIN_INSTALL_DIR) + "/" + kPluginFile);
    return out;
}

}  // namespace

void requireHierfaceElements()
{
    static std::once_flag once;
    static std::string failure;
    std::call_once(once, [] {
        ensureInit();
        if (haveElements()) return;
        std::string tried;
        for (const std::string& path : candidates()) {
            tried += (tried.empty() ? "" : ", ") + path;
            if (!std::filesystem::exists(path)) continue;
            GError* err = nullptr;
            GstPlugin* plugin = gst_plugin_load_file(path.c_str(), &err);
            if (plugin) gst_object_unref(plugin);
            if (err) g_error_free(err);
            if (haveElements()) return;
        }
        failure = "The hierface GStreamer plugin (" + std::string(kPluginFile) + ") was not found in " +
                  (tried.empty() ? std::string("any known folder") : tried) +
                  ": build it, or set GST_PLUGIN_PATH to its folder.";
    });
    if (!failure.empty()) throw IoError(failure);
}

}  // namespace hf::gst
