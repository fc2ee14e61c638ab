// Packing input of a drainage run (see packing_input.hpp).
#include "drilos/core/packing_input.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "drilos/base/error.hpp"
#include "drilos/base/hash.hpp"

#if __has_include("drilos/core/packing.hpp")
#include "drilos/core/packing.hpp"
#define DRILOS_HAVE_PACKING_IO 1
#else
#define DRILOS_HAVE_PACKING_IO 0
#endif

namespace drilos::core {
namespace {

bool is_h5(const std::filesystem::path& p) {
  const auto e = p.extension().string();
  return e == ".h5" || e == ".hdf5" || e == ".hdf";
}

#if !DRILOS_HAVE_PACKING_IO
// Text packing: one sphere per line, "x y z r [material [aggregate]]", '#' comments,
// whitespace or commas between fields.
Packing read_text(const std::filesystem::path& path, std::optional<std::pair<Vec3, Vec3>> box) {
  std::ifstream in(path);
  if (!in) fail(path.string(), "", "cannot open the file", "a readable packing file");
  Packing p;
  std::string line;
  int n_line = 0;
  while (std::getline(in, line)) {
    ++n_line;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t') c = ' ';
    std::istringstream ls(line);
    std::vector<double> v;
    std::string tok;
    while (ls >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
        fail(path.string(), "line " + std::to_string(n_line), "'" + tok + "'", "a number");
      v.push_back(x);
    }
    if (v.empty()) continue;
    if (v.size() < 4 || v.size() > 6)
      fail(path.string(), "line " + std::to_string(n_line), std::to_string(v.size()) + " fields",
           "x y z r [material [aggregate]]");
    if (!(v[3] > 0.0))
      fail(path.string(), "line " + std::to_string(n_line), "radius " + std::to_string(v[3]), "a radius > 0");
    p.position.emplace_back(v[0], v[1], v[2]);
    p.radius.push_back(v[3]);
    const double mat = v.size() > 4 ? v[4] : 0.0;
    if (mat != 0.0 && mat != 1.0)
      fail(path.string(), "line " + std::to_string(n_line), "material " + std::to_string(mat),
           "0 (matrix) or 1 (coating)");
    p.material.push_back(static_cast<std::int32_t>(mat));
    p.aggregate.push_back(v.size() > 5 ? static_cast<std::int32_t>(v[5]) : -1);
  }
  if (p.radius.empty()) fail(path.string(), "", "no spheres", "at least one line x y z r");
  if (box) {
    p.box_lo = box->first;
    p.box_hi = box->second;
  } else {
    p.box_lo = Vec3::Constant(std::numeric_limits<double>::infinity());
    p.box_hi = -p.box_lo;
    for (std::size_t i = 0; i < p.radius.size(); ++i) {
      p.box_lo = p.box_lo.cwiseMin(p.position[i] - Vec3::Constant(p.radius[i]));
      p.box_hi = p.box_hi.cwiseMax(p.position[i] + Vec3::Constant(p.radius[i]));
    }
  }
  for (std::size_t i = 0; i < p.radius.size(); ++i)
    for (int a = 0; a < 3; ++a)
      if (p.position[i][a] < p.box_lo[a] || p.position[i][a] > p.box_hi[a])
        fail(path.string(), "sphere " + std::to_string(i + 1), "a centre outside the box",
             "centres inside the box");
  p.description = "imported from " + path.filename().string();
  p.preset = path.string();
  return p;
}
#endif

}  // namespace

Packing load_packing(const std::filesystem::path& path, std::optional<std::pair<Vec3, Vec3>> box) {
  if (!std::filesystem::exists(path)) fail(path.string(), "", "no such file", "a packing file");
#if DRILOS_HAVE_PACKING_IO
  if (is_h5(path)) {
    Packing p = read_packing_h5(path);
    if (box) {
      p.box_lo = box->first;
      p.box_hi = box->second;
    }
    return p;
  }
  return read_packing_text(path, box);
#else
  if (is_h5(path))
    fail(path.string(), "", "an HDF5 packing", "a text packing: this build lacks the packing module");
  return read_text(path, box);
#endif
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
