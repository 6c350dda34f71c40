// One shape predictor per file per process (hf::ModelCache): loading the 95 MB model takes
// ≈0.6 s at -O2 (16 s under valgrind, docs/platform.md), and the predictor is
// read-only once loaded, so every landmarker shares it.
#include "hierface/track/dlib_landmarker.hpp"

#include "hierface/core/error.hpp"
#include "hierface/core/model_cache.hpp"

#include <dlib/image_processing/shape_predictor.h>

#include <filesystem>
#include <fstream>

namespace hf::track {

namespace {

std::shared_ptr<const dlib::shape_predictor> loadPredictor(const std::string& path)
{
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
        throw IoError(withPath(path, "no such shape predictor file (install libdlib-data or set the predictor path)."));
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError(withPath(path, "the shape predictor path is not a regular file."));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(withPath(path, "cannot open the shape predictor for reading."));
    auto sp = std::make_shared<dlib::shape_predictor>();
    try {
        dlib::deserialize(*sp, in);
    } catch (const std::bad_alloc&) {
        throw FormatError(withPath(path, "is not a dlib shape predictor (implausible sizes)."));
    } catch (const std::exception& e) {
        throw FormatError(withPath(path, std::string("is not a dlib shape predictor (") + e.what() + ")."));
    }
    if (sp->num_parts() != static_cast<unsigned long>(kNumLandmarks))
        throw FormatError(withPath(path, "is a shape predictor of " + std::to_string(sp->num_parts()) +
                                             " points; the iBUG-68 scheme needs 68."));
    return sp;
}

}  // namespace

std::shared_ptr<const dlib::shape_predictor> sharedShapePredictor(const std::string& path)
{
    // Keyed by the file's canonical path, size and modification time: a
    // rewritten predictor is loaded again. The latest one stays loaded.
    static ModelCache<dlib::shape_predictor> cache(1);
    return cache.get(path, loadPredictor).model;
}

}  // namespace hf::track
