// Opening a speaker model's appearance part for the commands that draw or
// analyse with it (render, resynth, modes, analyse), with the same errors.
#pragma once

#include "hierface/model/speaker_model.hpp"

#include <memory>
#include <string>
#include <vector>

namespace hf::cli {

using model::loadAppearanceModel;

// Copies the model file `from` to `to` (unless they are the same file) for
// a ModelWriter::update of the copy: written beside `to` and renamed over
// it, never in place, since a running pipeline may have `to` mapped
// (io/table.hpp). Throws hf::IoError naming `to`.
void copyModelFile(const std::string& from, const std::string& to);

// The node named `name`, or every node when `name` is empty. Throws
// hf::InvalidArgument naming the model's nodes when there is no such node.
std::vector<const model::NodeModel*> selectNodes(const model::SpeakerModel& m, const std::string& name,
                                                 const std::string& path);

}  // namespace hf::cli
