#pragma once
// One exception type for every user-facing failure (bad input, bad configuration,
// numerical breakdown). The message names the file, the key or line, what was found and
// what was expected; each executable's main catches it once and exits non-zero.
#include <stdexcept>
#include <string>

namespace drilos {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "FILE: WHERE: found FOUND, expected EXPECTED" (empty parts are left out).
[[noreturn]] void fail(const std::string& file, const std::string& where,
                       const std::string& found, const std::string& expected);

// Throws drilos::Error with `message` unless `ok`.
inline void require(bool ok, const std::string& message) {
  if (!ok) throw Error(message);
}

}  // namespace drilos
