#include "hierface/core/error.hpp"

namespace hf {

std::string withPath(const std::string& path, const std::string& msg)
{
    return path + ": " + msg;
}

}  // namespace hf
