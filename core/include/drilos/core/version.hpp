#pragma once
#include <string>

namespace drilos::core {
// Program version and build flags, written as provenance into every output file.
std::string version_string();
}  // namespace drilos::core
