#pragma once
// Number formatting shared by calib's error messages (8 significant digits).
#include <sstream>
#include <string>

namespace drilos::calib::detail {

inline std::string num(double v) {
  std::ostringstream s;
  s.precision(8);
  s << v;
  return s.str();
}

}  // namespace drilos::calib::detail
