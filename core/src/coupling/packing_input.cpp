// Packing input of a drainage run (see packing_input.hpp).
#include "drilos/core/packing_input.hpp"

#include <cstdio>
#include <fstream>
#include <vector>

#include "drilos/base/error.hpp"
#include "drilos/base/hash.hpp"
#include "drilos/core/packing.hpp"

namespace drilos::core {
namespace {

bool is_h5(const std::filesystem::path& p) {
  const auto e = p.extension().string();
  return e == ".h5" || e == ".hdf5" || e == ".hdf";
}

}  // namespace

Packing load_packing(const std::filesystem::path& path, std::optional<std::pair<Vec3, Vec3>> box) {
  if (!std::filesystem::exists(path)) fail(path.string(), "", "no such file", "a packing file");
  if (is_h5(path)) {
    Packing p = read_packing_h5(path);
    if (box) {
      p.box_lo = box->first;
      p.box_hi = box->second;
    }
    return p;
  }
  return read_packing_text(path, box);
}

std::string file_hash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path.string(), "", "cannot open the file", "a readable file");
  Hasher h;
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    h.bytes(buf.data(), static_cast<std::size_t>(in.gcount()));
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h.digest()));
  return hex;
}

}  // namespace drilos::core
