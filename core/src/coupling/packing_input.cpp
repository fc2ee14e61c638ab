// Packing input of a drainage run (see packing_input.hpp).
#include "drilos/core/packing_input.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <sstream>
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

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string vec(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4g, %.4g, %.4g)", v[0], v[1], v[2]);
  return buf;
}

}  // namespace

std::vector<std::string> check_packing_geometry(const Packing& p, const std::string& file) {
  const std::size_t n = p.radius.size();
  if (n == 0) fail(file, "", "no sphere", "at least one sphere");
  if (p.position.size() != n) fail(file, "", std::to_string(p.position.size()) + " centres and " + std::to_string(n) + " radii", "one centre per radius");
  if (!p.box_lo.allFinite() || !p.box_hi.allFinite() || !((p.box_hi.array() > p.box_lo.array()).all()))
    fail(file, "box", vec(p.box_lo) + " – " + vec(p.box_hi), "finite corners with lo < hi on every axis [m]");
  const Vec3 extent = p.box_hi - p.box_lo;
  const double tol = 1e-9 * extent.maxCoeff();
  double r_min = INFINITY, r_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::string sphere = "sphere " + std::to_string(i + 1) + " of " + std::to_string(n);
    if (!p.position[i].allFinite()) fail(file, sphere, "centre " + vec(p.position[i]), "finite coordinates [m]");
    if (!(p.radius[i] > 0.0) || !std::isfinite(p.radius[i])) fail(file, sphere, "radius " + g(p.radius[i]), "a finite radius > 0 [m]");
    if (((p.position[i] - p.box_lo).array() < -tol).any() || ((p.box_hi - p.position[i]).array() < -tol).any())
      fail(file, sphere, "centre " + vec(p.position[i]) + " outside the box " + vec(p.box_lo) + " – " + vec(p.box_hi),
           "every centre inside the box [m]");
    if (2.0 * p.radius[i] > extent.minCoeff() * (1.0 + 1e-9))
      fail(file, sphere, "diameter " + g(2.0 * p.radius[i]) + " m wider than the box (" + g(extent.minCoeff()) + " m)",
           "spheres smaller than the box");
    r_min = std::min(r_min, p.radius[i]);
    r_max = std::max(r_max, p.radius[i]);
  }
  // Duplicate centres: neighbours in lexicographic order; two spheres closer than 1e-9 of
  // the smaller radius have no contact normal and no pore between them
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Vec3 &pa = p.position[a], &pb = p.position[b];
    return pa[0] != pb[0] ? pa[0] < pb[0] : pa[1] != pb[1] ? pa[1] < pb[1] : pa[2] < pb[2];
  });
  for (std::size_t k = 1; k < n; ++k) {
    const std::size_t a = order[k - 1], b = order[k];
    if ((p.position[a] - p.position[b]).norm() <= 1e-9 * std::min(p.radius[a], p.radius[b]))
      fail(file, "spheres " + std::to_string(std::min(a, b) + 1) + " and " + std::to_string(std::max(a, b) + 1),
           "the same centre " + vec(p.position[a]), "distinct centres (a sphere listed twice?)");
  }
  // Scale: drilos reads SI metres; soil grains are µm to mm
  std::vector<std::string> warnings;
  if (r_max > 5e-3 || r_min < 1e-7)
    warnings.push_back(file + ": particle radii " + g(r_min) + " – " + g(r_max) +
                       " m, expected grains of 1e-7 – 5e-3 m: drilos reads SI metres (a packing in mm needs "
                       "a factor 1e-3); capillary entry pressures scale as 2γ/r (" + g(2 * 0.0728 / r_max) + " – " +
                       g(2 * 0.0728 / r_min) + " Pa here)");
  return warnings;
}

Packing load_packing(const std::filesystem::path& path, std::optional<std::pair<Vec3, Vec3>> box) {
  if (!std::filesystem::exists(path)) fail(path.string(), "", "no such file", "a packing file");
  Packing p;
  if (is_h5(path)) {
    p = read_packing_h5(path);
    if (box) {
      p.box_lo = box->first;
      p.box_hi = box->second;
    }
  } else {
    p = read_packing_text(path, box);
  }
  for (const auto& w : check_packing_geometry(p, path.string())) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return p;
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
