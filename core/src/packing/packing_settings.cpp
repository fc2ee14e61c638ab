// [packing] preset section → PackingSettings, and preset lookup.
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <sstream>
#include <vector>

#include "drilos/base/error.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/packing.hpp"

#ifndef DRILOS_SOURCE_DIR
#define DRILOS_SOURCE_DIR ""
#endif

namespace drilos::core {
namespace {

std::string num(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

double positive(const ConfigTable& t, const std::string& key, double fallback) {
  const double v = t.get(key, fallback);
  if (!(v > 0.0) || !std::isfinite(v)) t.fail(key, num(v), "a positive number");
  return v;
}

double fraction_open(const ConfigTable& t, const std::string& key, double fallback) {
  const double v = t.get(key, fallback);
  if (!(v > 0.0 && v < 1.0)) t.fail(key, num(v), "a number in (0, 1)");
  return v;
}

std::int64_t count(const ConfigTable& t, const std::string& key, std::int64_t fallback,
                   std::int64_t min) {
  const std::int64_t v = t.get<std::int64_t>(key, fallback);
  if (v < min || v > 100'000'000) t.fail(key, std::to_string(v), "an integer in [" + std::to_string(min) + ", 1e8]");
  return v;
}

AggregateClassSettings read_class(const ConfigTable& t, const AggregateClassSettings& d) {
  AggregateClassSettings c;
  c.diameter = positive(t, "diameter", d.diameter);
  c.primary_diameter = positive(t, "primary_diameter", d.primary_diameter);
  c.n_primaries = count(t, "n_primaries", d.n_primaries, 1);
  c.n_sites = count(t, "n_sites", d.n_sites, 0);
  if (c.primary_diameter >= c.diameter)
    t.fail("primary_diameter", num(c.primary_diameter), "less than diameter = " + num(c.diameter));
  // Primaries must fit the shell below random close packing (~0.64); the relative 1e-12
  // lets a fill of exactly 0.6 in decimal (75 primaries of 0.2 mm in 1 mm) pass its round-off
  const double fill = static_cast<double>(c.n_primaries) * std::pow(c.primary_diameter / c.diameter, 3);
  if (fill > 0.6 * (1.0 + 1e-12))
    t.fail("n_primaries", std::to_string(c.n_primaries) + " (shell solid fraction " + num(fill) + ")",
           "n_primaries x (primary_diameter / diameter)^3 <= 0.6 so that they fit the shell");
  return c;
}

}  // namespace

PackingSettings read_packing_settings(const ConfigTable& t) {
  const PackingSettings d;
  PackingSettings s;
  s.preset = t.source();
  const std::int64_t seed = t.get<std::int64_t>("seed", static_cast<std::int64_t>(d.seed));
  if (seed < 0) t.fail("seed", std::to_string(seed), "a non-negative integer");
  s.seed = static_cast<std::uint64_t>(seed);
  s.porosity = fraction_open(t, "porosity", d.porosity);
  s.crop_fraction = t.get("crop_fraction", d.crop_fraction);
  if (!(s.crop_fraction > 0.0 && s.crop_fraction <= 1.0))
    t.fail("crop_fraction", num(s.crop_fraction), "a number in (0, 1]");
  s.bond_gap = t.get("bond_gap", d.bond_gap);
  if (!(s.bond_gap >= 0.0 && s.bond_gap < 1.0)) t.fail("bond_gap", num(s.bond_gap), "a number in [0, 1)");
  s.weibull_shape = positive(t, "weibull_shape", d.weibull_shape);
  s.coarse = read_class(t.sub("coarse"), d.coarse);
  s.fine = read_class(t.sub("fine"), d.fine);
  if (s.coarse.n_sites + s.fine.n_sites < 1)
    t.sub("fine").fail("n_sites", "0 sites in both classes", "at least one aggregate site");
  const ConfigTable c = t.sub("coating");
  s.coating.enabled = c.get<bool>("enabled", d.coating.enabled);
  s.coating.thickness = positive(c, "thickness", d.coating.thickness);
  s.coating.primary_diameter = positive(c, "primary_diameter", d.coating.primary_diameter);
  s.coating.porosity = fraction_open(c, "porosity", d.coating.porosity);
  s.coating.bond_interface = c.get<bool>("bond_interface", d.coating.bond_interface);
  s.coating.conform = c.get<bool>("conform", d.coating.conform);
  if (s.coating.primary_diameter > s.coating.thickness)
    c.fail("primary_diameter", num(s.coating.primary_diameter),
           "at most the thickness = " + num(s.coating.thickness));
  if (s.coating.porosity < 0.2)
    c.fail("porosity", num(s.coating.porosity), "at least 0.2 (denser than any sphere packing)");
  if (s.porosity < 0.3) t.fail("porosity", num(s.porosity), "at least 0.3 (the geometric compaction stops near jamming)");
  const ConfigTable n = t.sub("compaction");
  s.compaction.overlap_tolerance = positive(n, "overlap_tolerance", d.compaction.overlap_tolerance);
  s.compaction.final_overlap_tolerance = positive(n, "final_overlap_tolerance", d.compaction.final_overlap_tolerance);
  s.compaction.max_sweeps = count(n, "max_sweeps", d.compaction.max_sweeps, 1);
  s.compaction.max_strain_step = fraction_open(n, "max_strain_step", d.compaction.max_strain_step);
  s.compaction.porosity_tolerance = fraction_open(n, "porosity_tolerance", d.compaction.porosity_tolerance);
  return s;
}

std::string packing_settings_toml(const PackingSettings& s) {
  std::ostringstream o;
  o << "[packing]\n"
    << "seed = " << s.seed << "\n"
    << "porosity = " << num(s.porosity) << "\n"
    << "crop_fraction = " << num(s.crop_fraction) << "\n"
    << "bond_gap = " << num(s.bond_gap) << "\n"
    << "weibull_shape = " << num(s.weibull_shape) << "\n";
  for (const auto& [name, c] : {std::pair{"coarse", s.coarse}, std::pair{"fine", s.fine}}) {
    o << "[packing." << name << "]\n"
      << "diameter = " << num(c.diameter) << "\n"
      << "primary_diameter = " << num(c.primary_diameter) << "\n"
      << "n_primaries = " << c.n_primaries << "\n"
      << "n_sites = " << c.n_sites << "\n";
  }
  o << "[packing.coating]\n"
    << "enabled = " << (s.coating.enabled ? "true" : "false") << "\n"
    << "thickness = " << num(s.coating.thickness) << "\n"
    << "primary_diameter = " << num(s.coating.primary_diameter) << "\n"
    << "porosity = " << num(s.coating.porosity) << "\n"
    << "bond_interface = " << (s.coating.bond_interface ? "true" : "false") << "\n"
    << "conform = " << (s.coating.conform ? "true" : "false") << "\n"
    << "[packing.compaction]\n"
    << "overlap_tolerance = " << num(s.compaction.overlap_tolerance) << "\n"
    << "final_overlap_tolerance = " << num(s.compaction.final_overlap_tolerance) << "\n"
    << "max_sweeps = " << s.compaction.max_sweeps << "\n"
    << "max_strain_step = " << num(s.compaction.max_strain_step) << "\n"
    << "porosity_tolerance = " << num(s.compaction.porosity_tolerance) << "\n";
  return o.str();
}

namespace {

std::vector<std::filesystem::path> data_dir_candidates() {
  namespace fs = std::filesystem;
  std::vector<fs::path> c;
  if (const char* env = std::getenv("DRILOS_DATA_DIR"); env && *env) c.emplace_back(env);
  if (*DRILOS_SOURCE_DIR) c.push_back(fs::path(DRILOS_SOURCE_DIR) / "data");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // Build tree (build/<preset>/pipeline/x), install tree (<prefix>/bin/x)
    const fs::path dir = exe.parent_path();
    c.push_back(dir / "data");
    c.push_back(dir.parent_path() / "share" / "drilos" / "data");
    c.push_back(dir.parent_path().parent_path().parent_path() / "data");
  }
  return c;
}

}  // namespace

std::filesystem::path data_dir() {
  std::string tried;
  for (const auto& d : data_dir_candidates()) {
    if (std::filesystem::is_directory(d / "presets")) return d;
    tried += (tried.empty() ? "" : ", ") + d.string();
  }
  fail("", "data directory", "none of " + tried, "a folder with presets/ (set DRILOS_DATA_DIR)");
}

std::filesystem::path resolve_preset(const std::string& name) {
  namespace fs = std::filesystem;
  if (name.empty()) fail("", "preset", "an empty name", "a preset name (ci, demo, paper, paper-diameters) or a TOML file");
  const bool looks_like_path = name.find('/') != std::string::npos ||
                               (name.size() > 5 && name.compare(name.size() - 5, 5, ".toml") == 0);
  if (looks_like_path || fs::is_regular_file(name)) {
    if (!fs::is_regular_file(name)) fail(name, "", "no such file", "a preset TOML file");
    return fs::path(name);
  }
  std::string tried;
  for (const auto& d : data_dir_candidates()) {
    const fs::path p = d / "presets" / (name + ".toml");
    if (fs::is_regular_file(p)) return p;
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  fail("", "preset '" + name + "'", "no file among " + tried,
       "a preset name (ci, demo, paper, paper-diameters) or a TOML file (the data folder can be set with DRILOS_DATA_DIR)");
}

}  // namespace drilos::core
