#include "drilos/base/error.hpp"

#include <sstream>

namespace drilos {

void fail(const std::string& file, const std::string& where, const std::string& found,
          const std::string& expected) {
  std::ostringstream msg;
  const char* sep = "";
  if (!file.empty()) { msg << file; sep = ": "; }
  if (!where.empty()) { msg << sep << where; sep = ": "; }
  if (!found.empty()) { msg << sep << "found " << found; sep = ", "; }
  if (!expected.empty()) msg << (found.empty() ? (*sep ? ": " : "") : ", ") << "expected " << expected;
  throw Error(msg.str());
}

}  // namespace drilos
