#include "drilos/core/version.hpp"

#include "drilos/version.hpp"

namespace drilos::core {
std::string version_string() {
  return std::string("drilos ") + kVersion + " (" + __DATE__ + ", g++ " + __VERSION__ + ")";
}
}  // namespace drilos::core
