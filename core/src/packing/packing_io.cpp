// Packing files: HDF5 (the pipeline's format, layout in docs/formats.md §1.1) and plain text.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/packing.hpp"
#include "drilos/core/version.hpp"

namespace drilos::core {
namespace {

constexpr const char* kFormat = "drilos-packing";
constexpr std::int64_t kFormatVersion = 1;

std::string shortest(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

[[noreturn]] void bad_dataset(const std::string& file, const std::string& name, const std::string& found,
                              const std::string& expected) {
  fail(file, "dataset '" + name + "'", found, expected);
}

std::string shape_str(const h5::Shape& s) {
  std::string out = "shape (";
  for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + ")";
}

}  // namespace

void write_packing_h5(const std::filesystem::path& path, const Packing& p, const std::string& settings_toml) {
  const std::size_t n = p.size();
  if (p.position.size() != n || p.material.size() != n || p.aggregate.size() != n)
    fail(path.string(), "", "inconsistent packing arrays", "one position, radius, material, aggregate per particle");
  AtomicFile out(path);
  {
    auto f = h5::File::create(out.temp_path());
    // Particles
    std::vector<double> pos(3 * n);
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) pos[3 * i + static_cast<std::size_t>(a)] = p.position[i][a];
    f.write<double>("particles/position", pos.data(), {n, 3}, "m");
    f.write("particles/radius", p.radius, "m");
    f.write("particles/material", p.material);
    f.set_attr("particles/material", "values", "0 matrix, 1 coating");
    f.write("particles/aggregate", p.aggregate);
    f.set_attr("particles/aggregate", "values", "index into aggregates/class, -1 none (coating)");
    f.write("aggregates/class", p.aggregate_class);
    f.set_attr("aggregates/class", "values", "0 coarse, 1 fine");
    // Bonds
    const std::size_t nb = p.bonds.size();
    std::vector<std::int32_t> pairs(2 * nb);
    std::vector<double> factor(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      pairs[2 * b] = p.bonds[b].i;
      pairs[2 * b + 1] = p.bonds[b].j;
      factor[b] = p.bonds[b].strength_factor;
    }
    f.write<std::int32_t>("bonds/pairs", pairs.data(), {nb, 2});
    f.write("bonds/strength_factor", factor, "1");
    f.set_attr("bonds/strength_factor", "meaning",
               "bond tensile strength = factor x nominal strength; factor = X / Gamma(1 + 1/k), X ~ Weibull(k, 1)");
    // Box
    const std::vector<double> lo{p.box_lo[0], p.box_lo[1], p.box_lo[2]};
    const std::vector<double> hi{p.box_hi[0], p.box_hi[1], p.box_hi[2]};
    f.write("box/lo", lo, "m");
    f.write("box/hi", hi, "m");
    // Provenance (no time stamps: same seed, same bytes)
    f.set_attr("/", "format", kFormat);
    f.set_attr("/", "format_version", kFormatVersion);
    f.set_attr("/", "preset", p.preset);
    f.set_attr("/", "seed", static_cast<std::int64_t>(p.seed));
    f.set_attr("/", "program_version", version_string());
    f.set_attr("/", "description", p.description);
    f.set_attr("/", "settings", settings_toml);
    f.set_attr("/", "z_axis", "vertical, up; bottom face z = box/lo[2] is the drained (wet sand) face");
  }
  out.commit();
}

Packing read_packing_h5(const std::filesystem::path& path) {
  const auto f = h5::File::open(path);
  const std::string file = path.string();
  if (!f.has_attr("/", "format") || f.attr_string("/", "format") != kFormat)
    fail(file, "attribute '/@format'", f.has_attr("/", "format") ? f.attr_string("/", "format") : "nothing",
         std::string("'") + kFormat + "' (a file written by drilos-pack)");
  Packing p;
  h5::Shape s;
  const auto pos = f.read<double>("particles/position", &s);
  if (s.size() != 2 || s[1] != 3) bad_dataset(file, "particles/position", shape_str(s), "shape (n, 3)");
  const std::size_t n = s[0];
  p.radius = f.read<double>("particles/radius", &s);
  if (s.size() != 1 || s[0] != n) bad_dataset(file, "particles/radius", shape_str(s), "shape (" + std::to_string(n) + ")");
  p.material = f.read<std::int32_t>("particles/material", &s);
  if (s.size() != 1 || s[0] != n) bad_dataset(file, "particles/material", shape_str(s), "shape (" + std::to_string(n) + ")");
  p.aggregate = f.read<std::int32_t>("particles/aggregate", &s);
  if (s.size() != 1 || s[0] != n) bad_dataset(file, "particles/aggregate", shape_str(s), "shape (" + std::to_string(n) + ")");
  p.aggregate_class = f.read<std::int32_t>("aggregates/class", &s);
  const auto pairs = f.read<std::int32_t>("bonds/pairs", &s);
  if (!(s.size() == 2 && s[1] == 2)) bad_dataset(file, "bonds/pairs", shape_str(s), "shape (n_bonds, 2)");
  const std::size_t nb = s[0];
  const auto factor = f.read<double>("bonds/strength_factor", &s);
  if (s.size() != 1 || s[0] != nb) bad_dataset(file, "bonds/strength_factor", shape_str(s), "shape (" + std::to_string(nb) + ")");
  const auto lo = f.read<double>("box/lo", &s);
  if (lo.size() != 3) bad_dataset(file, "box/lo", shape_str(s), "3 values");
  const auto hi = f.read<double>("box/hi", &s);
  if (hi.size() != 3) bad_dataset(file, "box/hi", shape_str(s), "3 values");
  // Values
  p.position.resize(n);
  const auto n_agg = static_cast<std::int32_t>(p.aggregate_class.size());
  for (std::size_t i = 0; i < n; ++i) {
    p.position[i] = Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
    if (!p.position[i].allFinite()) bad_dataset(file, "particles/position", "a non-finite value at row " + std::to_string(i), "finite coordinates");
    if (!(p.radius[i] > 0.0) || !std::isfinite(p.radius[i]))
      bad_dataset(file, "particles/radius", shortest(p.radius[i]) + " at row " + std::to_string(i), "a positive radius");
    if (p.material[i] != kMatrix && p.material[i] != kCoating)
      bad_dataset(file, "particles/material", std::to_string(p.material[i]) + " at row " + std::to_string(i), "0 (matrix) or 1 (coating)");
    if (p.aggregate[i] < -1 || p.aggregate[i] >= n_agg)
      bad_dataset(file, "particles/aggregate", std::to_string(p.aggregate[i]) + " at row " + std::to_string(i),
                  "-1 or an index below " + std::to_string(n_agg));
  }
  for (std::size_t k = 0; k < p.aggregate_class.size(); ++k)
    if (p.aggregate_class[k] != 0 && p.aggregate_class[k] != 1)
      bad_dataset(file, "aggregates/class", std::to_string(p.aggregate_class[k]) + " at row " + std::to_string(k), "0 or 1");
  p.bonds.resize(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    p.bonds[b] = PackingBond{.i = pairs[2 * b], .j = pairs[2 * b + 1], .strength_factor = factor[b]};
    if (p.bonds[b].i < 0 || p.bonds[b].j <= p.bonds[b].i || static_cast<std::size_t>(p.bonds[b].j) >= n)
      bad_dataset(file, "bonds/pairs", "(" + std::to_string(p.bonds[b].i) + ", " + std::to_string(p.bonds[b].j) + ") at row " + std::to_string(b),
                  "0 <= i < j < " + std::to_string(n));
    if (!(factor[b] > 0.0) || !std::isfinite(factor[b]))
      bad_dataset(file, "bonds/strength_factor", shortest(factor[b]) + " at row " + std::to_string(b), "a positive factor");
  }
  p.box_lo = Vec3(lo[0], lo[1], lo[2]);
  p.box_hi = Vec3(hi[0], hi[1], hi[2]);
  if (!((p.box_hi.array() > p.box_lo.array()).all())) fail(file, "datasets 'box/lo', 'box/hi'", "an empty box", "lo < hi on every axis");
  p.preset = f.has_attr("/", "preset") ? f.attr_string("/", "preset") : "";
  p.seed = f.has_attr("/", "seed") ? static_cast<std::uint64_t>(f.attr_int("/", "seed")) : 0;
  p.description = f.has_attr("/", "description") ? f.attr_string("/", "description") : "";
  return p;
}

Packing read_packing_text(const std::filesystem::path& path, std::optional<std::pair<Vec3, Vec3>> box) {
  std::ifstream in(path);
  const std::string file = path.string();
  if (!in) fail(file, "", "cannot open the file", "a readable text packing (x y z r [material] per line)");
  Packing p;
  std::optional<std::pair<Vec3, Vec3>> header_box;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    const std::string where = "line " + std::to_string(line_no);
    // "# box x0 y0 z0 x1 y1 z1" (written by write_packing_text) gives the box
    const auto hash = line.find('#');
    if (hash != std::string::npos) {
      std::istringstream c(line.substr(hash + 1));
      std::string word;
      double v[6];
      if ((c >> word) && word == "box" && (c >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]))
        header_box = std::pair{Vec3(v[0], v[1], v[2]), Vec3(v[3], v[4], v[5])};
      line.resize(hash);
    }
    for (char& ch : line)
      if (ch == ',' || ch == ';' || ch == '\t' || ch == '\r') ch = ' ';
    std::istringstream ls(line);
    std::vector<std::string> tok;
    for (std::string t; ls >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    if (tok.size() < 4 || tok.size() > 6)
      fail(file, where, std::to_string(tok.size()) + " fields", "4 to 6 fields: x y z r [material [aggregate]]");
    double v[4];
    for (int k = 0; k < 4; ++k) {
      const auto& t = tok[static_cast<std::size_t>(k)];
      const auto res = std::from_chars(t.data(), t.data() + t.size(), v[k]);
      if (res.ec != std::errc() || res.ptr != t.data() + t.size() || !std::isfinite(v[k]))
        fail(file, where, "'" + t + "' in field " + std::to_string(k + 1), "a finite number");
    }
    if (!(v[3] > 0.0)) fail(file, where, "radius " + tok[3], "a positive radius [m]");
    std::int32_t mat = kMatrix;
    if (tok.size() >= 5) {
      const auto& t = tok[4];
      const auto res = std::from_chars(t.data(), t.data() + t.size(), mat);
      if (res.ec != std::errc() || res.ptr != t.data() + t.size() || (mat != kMatrix && mat != kCoating))
        fail(file, where, "material '" + t + "'", "0 (matrix) or 1 (coating)");
    }
    std::int32_t agg = -1;
    if (tok.size() == 6) {
      const auto& t = tok[5];
      const auto res = std::from_chars(t.data(), t.data() + t.size(), agg);
      if (res.ec != std::errc() || res.ptr != t.data() + t.size() || agg < -1)
        fail(file, where, "aggregate '" + t + "'", "an aggregate id ≥ 0, or -1 for none");
    }
    p.position.emplace_back(v[0], v[1], v[2]);
    p.radius.push_back(v[3]);
    p.material.push_back(mat);
    p.aggregate.push_back(agg);
  }
  if (p.size() == 0) fail(file, "", "no sphere", "at least one line x y z r [material]");
  // Aggregate ids of the file: one aggregate (class coarse, 0) per id up to the largest
  const std::int32_t max_agg = *std::max_element(p.aggregate.begin(), p.aggregate.end());
  p.aggregate_class.assign(static_cast<std::size_t>(max_agg + 1), 0);
  if (!box) box = header_box;
  if (box) {
    p.box_lo = box->first;
    p.box_hi = box->second;
    if (!((p.box_hi.array() > p.box_lo.array()).all())) fail(file, "box", "an empty box", "lo < hi on every axis");
  } else {
    p.box_lo = p.position[0] - Vec3::Constant(p.radius[0]);
    p.box_hi = p.position[0] + Vec3::Constant(p.radius[0]);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.box_lo = p.box_lo.cwiseMin(p.position[i] - Vec3::Constant(p.radius[i]));
      p.box_hi = p.box_hi.cwiseMax(p.position[i] + Vec3::Constant(p.radius[i]));
    }
  }
  p.preset = "";
  p.description = "imported from " + file;
  return p;
}

void write_packing_text(const std::filesystem::path& path, const Packing& p) {
  std::string s = "# drilos packing: x y z r material (SI units: m; material 0 matrix, 1 coating)\n";
  s += "# box " + shortest(p.box_lo[0]) + " " + shortest(p.box_lo[1]) + " " + shortest(p.box_lo[2]) + " " +
       shortest(p.box_hi[0]) + " " + shortest(p.box_hi[1]) + " " + shortest(p.box_hi[2]) + "\n";
  for (std::size_t i = 0; i < p.size(); ++i) {
    s += shortest(p.position[i][0]) + " " + shortest(p.position[i][1]) + " " + shortest(p.position[i][2]) + " " +
         shortest(p.radius[i]) + " " + std::to_string(p.material[i]) + "\n";
  }
  write_text_atomic(path, s);
}

}  // namespace drilos::core
