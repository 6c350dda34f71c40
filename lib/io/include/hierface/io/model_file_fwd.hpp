// The model file's reader and writer declared without their definitions
// (model_file.hpp): for headers of models that save and load themselves,
// so that including a model does not include the container.
#pragma once

namespace hf::io {
class ModelWriter;
class ModelReader;
}  // namespace hf::io
