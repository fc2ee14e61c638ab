// Range finding before a sweep (range_finding.hpp).
#include "drilos/pipeline/range_finding.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/hash.hpp"
#include "drilos/base/toml_config.hpp"
#include "text_out.hpp"

namespace drilos::pipeline {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using text::num;

MaterialRanges& ranges_of(SweepSettings& s) { return s.material == core::kCoating ? s.coating : s.matrix; }

// Identity of one probe: packing, simulation settings and its two parameter values.
std::string probe_identity(const core::SimulationSettings& sim, std::int32_t material,
                           const std::vector<double>& params, const std::string& packing_hash) {
  core::SimulationSettings sk = settings_for_draw(sim, material, params);
  sk.dem.n_threads = 1;
  const std::string text = core::settings_toml(sk) + "\npacking " + packing_hash + "\nprobe";
  Hasher h;
  h.bytes(text.data(), text.size());
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h.digest()));
  return buf;
}


// The 4 corners and the centre (geometric where a range is on a log scale) of the ranges.
std::vector<std::vector<double>> probe_points(const MaterialRanges& r) {
  const auto mid = [](double lo, double hi, bool log) { return log ? std::sqrt(lo * hi) : 0.5 * (lo + hi); };
  return {{r.young_min_Pa, r.bond_strength_min_Pa},
          {r.young_min_Pa, r.bond_strength_max_Pa},
          {r.young_max_Pa, r.bond_strength_min_Pa},
          {r.young_max_Pa, r.bond_strength_max_Pa},
          {mid(r.young_min_Pa, r.young_max_Pa, r.young_log),
           mid(r.bond_strength_min_Pa, r.bond_strength_max_Pa, r.bond_strength_log)}};
}

// Eq. 8 objective of one probe against the target [-].
double objective(const SimulationRecord& p, const std::array<double, 3>& t) {
  return (std::abs((p.a - t[0]) / t[0]) + std::abs((p.b - t[1]) / t[1]) + std::abs((p.c - t[2]) / t[2])) / 3.0;
}

std::string ranges_toml(const std::string& table, const MaterialRanges& r) {
  std::ostringstream o;
  o << "[" << table << "]\n";
  o << "young_min = " << num(r.young_min_Pa) << "            # [Pa]\n";
  o << "young_max = " << num(r.young_max_Pa) << "            # [Pa]\n";
  o << "young_log = " << (r.young_log ? "true" : "false") << "\n";
  o << "bond_strength_min = " << num(r.bond_strength_min_Pa) << "    # [Pa]\n";
  o << "bond_strength_max = " << num(r.bond_strength_max_Pa) << "    # [Pa]\n";
  o << "bond_strength_log = " << (r.bond_strength_log ? "true" : "false") << "\n";
  return o.str();
}

void write_result(const std::filesystem::path& path, const RangeFindingResult& r, std::int32_t material) {
  static const char* kNames[3] = {"a", "b", "c"};
  std::ostringstream o;
  o << "# Range finding of the " << material_name(material) << " micro parameters before the sweep\n";
  o << "# (drilos run, docs/pipe.md § ranges). Probes: corners and centre of each round's ranges.\n";
  o << "reached = " << (r.reached ? "true" : "false") << "      # every target (mean ± se) inside the probes' span\n";
  o << "at_limits = " << (r.at_limits ? "true" : "false") << "\n";
  o << "rounds = " << r.rounds << "\n";
  o << "n_probes = " << r.probes.size() << "      # probes/probe_00000.h5 …, in the order of [[probe]] below\n";
  o << "nearest_objective = " << num(r.nearest_objective) << "   # Eq. 8 of the probe nearest the target [-]\n";
  o << "nearest_params = [" << num(r.nearest_params.empty() ? kNaN : r.nearest_params[0]) << ", "
    << num(r.nearest_params.size() < 2 ? kNaN : r.nearest_params[1]) << "]   # [Pa] young, bond_strength\n";
  o << "nearest_macro = [" << num(r.nearest[0]) << ", " << num(r.nearest[1]) << ", " << num(r.nearest[2])
    << "]   # a [1/Pa], b [1/Pa], c [-]\n\n";
  o << ranges_toml("original", r.original) << "\n" << ranges_toml("found", r.found) << "\n";
  for (int k = 0; k < 3; ++k) {
    o << "[target." << kNames[k] << "]\n";
    o << "mean = " << num(r.target[static_cast<std::size_t>(k)]) << "\nse = " << num(r.target_se[static_cast<std::size_t>(k)])
      << "\nspan = [" << num(r.span_min[static_cast<std::size_t>(k)]) << ", " << num(r.span_max[static_cast<std::size_t>(k)])
      << "]\ninside = " << (r.inside[static_cast<std::size_t>(k)] ? "true" : "false") << "\n\n";
  }
  for (std::size_t k = 0; k < r.probes.size(); ++k) {
    const SimulationRecord& p = r.probes[k];
    o << "[[probe]]\nround = " << r.probe_round[k] << "\nyoung = " << num(p.params[0])
      << "\nbond_strength = " << num(p.params[1]) << "\nstatus = \"" << to_string(p.status) << "\"\n";
    if (!p.reason.empty()) o << "reason = " << text::quote(p.reason) << "\n";
    o << "a = " << num(p.a) << "\nb = " << num(p.b) << "\nc = " << num(p.c) << "\nx_star = " << num(p.x_star)
      << "\nn_unconverged = " << p.n_unconverged << "\n";
    if (p.dt_halvings > 0) o << "dt_halvings = " << p.dt_halvings << "\n";
    o << "\n";
  }
  write_text_atomic(path, o.str());
}

}  // namespace

RangeFindingSettings read_range_finding_settings(const ConfigTable& t) {
  RangeFindingSettings s;
  s.enabled = t.get<bool>("enabled", s.enabled);
  s.widen_factor = t.get("widen_factor", s.widen_factor);
  if (!(s.widen_factor > 1.0) || !std::isfinite(s.widen_factor))
    t.fail("widen_factor", num(s.widen_factor), "a finite factor > 1");
  const std::int64_t rounds = t.get<std::int64_t>("max_rounds", s.max_rounds);
  if (rounds < 0 || rounds > 20) t.fail("max_rounds", std::to_string(rounds), "an integer in 0 … 20");
  s.max_rounds = static_cast<int>(rounds);
  const auto limits = [&](const std::string& key, double& lo, double& hi) {
    if (!t.has(key)) return;
    const auto v = t.require<std::vector<double>>(key);
    if (v.size() != 2 || !(v[0] > 0.0) || !(v[1] > v[0]) || !std::isfinite(v[1]))
      t.fail(key, std::to_string(v.size()) + " values", "[lower, upper] with 0 < lower < upper [Pa]");
    lo = v[0];
    hi = v[1];
  };
  limits("young_limits", s.young_min_Pa, s.young_max_Pa);
  limits("bond_strength_limits", s.bond_strength_min_Pa, s.bond_strength_max_Pa);
  s.reuse_probes = t.get<bool>("reuse_probes", s.reuse_probes);
  return s;
}

std::string range_finding_toml(const RangeFindingSettings& s) {
  std::ostringstream o;
  o << "[sweep.range_finding]\nenabled = " << (s.enabled ? "true" : "false") << "\nwiden_factor = "
    << num(s.widen_factor) << "\nmax_rounds = " << s.max_rounds << "\nyoung_limits = [" << num(s.young_min_Pa) << ", "
    << num(s.young_max_Pa) << "]\nbond_strength_limits = [" << num(s.bond_strength_min_Pa) << ", "
    << num(s.bond_strength_max_Pa) << "]\nreuse_probes = " << (s.reuse_probes ? "true" : "false") << "\n";
  return o.str();
}

RangeFindingResult find_ranges(const core::Packing& packing, const core::SimulationSettings& sim_in,
                               const SweepSettings& sweep, const RangeFindingSettings& rf,
                               const calib::MacroParameters& target, const std::filesystem::path& dir,
                               const std::string& packing_hash, std::ostream& log) {
  RangeFindingResult out;
  SweepSettings s = sweep;
  // One DEM thread per probe, as each sweep simulation (results do not depend on it); the
  // probes of a round run `jobs` at a time
  core::SimulationSettings sim = sim_in;
  sim.dem.n_threads = 1;
  out.original = ranges_of(s);
  out.target = {target.a, target.b, target.c};
  out.target_se = {target.se_a, target.se_b, target.se_c};
  for (double t : out.target)
    if (!(std::abs(t) > 0.0) || !std::isfinite(t))
      fail("range finding", "target", num(t), "finite, non-zero empirical a, b, c");
  std::filesystem::create_directories(dir / "probes");
  const std::string mname = material_name(s.material);
  std::int64_t next = 0;
  out.nearest_objective = std::numeric_limits<double>::infinity();
  for (int round = 0;; ++round) {
    MaterialRanges& r = ranges_of(s);
    // Probe the corners and the centre (each probe resumable from its file), `jobs` at a
    // time; each on a fresh thread with one OpenMP thread, as a sweep's simulations
    const auto points = probe_points(r);
    std::vector<SimulationRecord> recs(points.size());
    std::vector<std::filesystem::path> paths(points.size());
    std::vector<std::string> ids(points.size());
    std::vector<std::size_t> todo;
    std::vector<std::int64_t> same_as(points.size(), -1);  // an earlier probe at these parameters
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::int64_t index = next + static_cast<std::int64_t>(k);
      paths[k] = probe_path(dir, index);
      ids[k] = probe_identity(sim, s.material, points[k], packing_hash);
      // A corner already at its limits in the last round is the same simulation: not run again
      for (std::size_t e = 0; e < out.probes.size() && same_as[k] < 0; ++e)
        if (out.probes[e].params == points[k]) same_as[k] = static_cast<std::int64_t>(e);
      if (std::filesystem::exists(paths[k])) recs[k] = read_run_record(paths[k], ids[k]);
      else if (same_as[k] >= 0) {
        recs[k] = out.probes[static_cast<std::size_t>(same_as[k])];
        recs[k].index = index;
        write_run_record(paths[k], recs[k], ids[k]);
      } else todo.push_back(k);
    }
    const auto errors = run_on_fresh_threads(s.jobs, todo.size(), [&](std::size_t q) {
      const std::size_t k = todo[q];
      recs[k] = run_one(packing, sim, s, next + static_cast<std::int64_t>(k), points[k]);
      write_run_record(paths[k], recs[k], ids[k]);
    });
    if (!errors.empty()) throw Error(errors.front());
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto& params = points[k];
      SimulationRecord& rec = recs[k];
      log << "  " << mname << " ranges: probe " << next << " (round " << round << ") E " << text::sig4(params[0])
          << " Pa, σt " << text::sig4(params[1]) << " Pa: "
          << (rec.status == RunStatus::ok
                  ? "a " + text::sig4(rec.a) + ", b " + text::sig4(rec.b) + ", c " + text::sig4(rec.c)
                  : std::string(to_string(rec.status)) + " (" + rec.reason + ")")
          << (same_as[k] >= 0 ? " (the simulation of probe " + std::to_string(same_as[k]) + ")" : std::string())
          << dt_halving_note(rec.dt_halvings)
          << "\n" << std::flush;
      out.probes.push_back(rec);
      out.probe_round.push_back(round);
      ++next;
    }
    // Span of the responses of this round's probes; where the targets lie
    out.span_min.fill(std::numeric_limits<double>::infinity());
    out.span_max.fill(-std::numeric_limits<double>::infinity());
    for (std::size_t k = out.probes.size() - 5; k < out.probes.size(); ++k) {
      const SimulationRecord& p = out.probes[k];
      if (p.status != RunStatus::ok) continue;
      const std::array<double, 3> m = {p.a, p.b, p.c};
      for (std::size_t q = 0; q < 3; ++q) {
        out.span_min[q] = std::min(out.span_min[q], m[q]);
        out.span_max[q] = std::max(out.span_max[q], m[q]);
      }
    }
    for (const SimulationRecord& p : out.probes) {
      if (p.status != RunStatus::ok) continue;
      const double of = objective(p, out.target);
      if (of < out.nearest_objective) {
        out.nearest_objective = of;
        out.nearest = {p.a, p.b, p.c};
        out.nearest_params = p.params;
      }
    }
    out.reached = true;
    for (std::size_t q = 0; q < 3; ++q) {
      const double lo = out.target[q] - out.target_se[q], hi = out.target[q] + out.target_se[q];
      out.inside[q] = hi >= out.span_min[q] && lo <= out.span_max[q];
      out.reached = out.reached && out.inside[q];
    }
    out.found = r;
    out.rounds = round;
    if (out.reached || round >= rf.max_rounds) break;
    // Widen both ranges at both ends on a log scale, within the limits
    MaterialRanges w = r;
    w.young_min_Pa = std::max(rf.young_min_Pa, r.young_min_Pa / rf.widen_factor);
    w.young_max_Pa = std::min(rf.young_max_Pa, r.young_max_Pa * rf.widen_factor);
    w.bond_strength_min_Pa = std::max(rf.bond_strength_min_Pa, r.bond_strength_min_Pa / rf.widen_factor);
    w.bond_strength_max_Pa = std::min(rf.bond_strength_max_Pa, r.bond_strength_max_Pa * rf.widen_factor);
    w.young_log = w.bond_strength_log = true;
    if (w.young_min_Pa == r.young_min_Pa && w.young_max_Pa == r.young_max_Pa &&
        w.bond_strength_min_Pa == r.bond_strength_min_Pa && w.bond_strength_max_Pa == r.bond_strength_max_Pa) {
      out.at_limits = true;
      break;
    }
    r = w;
  }
  // The verdict, plainly
  if (out.reached) {
    log << "  " << mname << " ranges: targets inside the response of E " << text::sig4(out.found.young_min_Pa) << " … "
        << text::sig4(out.found.young_max_Pa) << " Pa, σt " << text::sig4(out.found.bond_strength_min_Pa) << " … "
        << text::sig4(out.found.bond_strength_max_Pa) << " Pa\n";
  } else {
    std::ostringstream w;
    w << "warning: " << mname << " range finding: the empirical a, b, c (mean ± se) are not all inside the "
      << "response of the ranges tried (E " << text::sig4(out.found.young_min_Pa) << " … " << text::sig4(out.found.young_max_Pa)
      << " Pa, σt " << text::sig4(out.found.bond_strength_min_Pa) << " … " << text::sig4(out.found.bond_strength_max_Pa)
      << " Pa" << (out.at_limits ? ", the preset's limits" : "") << "); nearest probe: a " << text::sig4(out.nearest[0])
      << ", b " << text::sig4(out.nearest[1]) << ", c " << text::sig4(out.nearest[2]) << " (targets " << text::sig4(out.target[0]) << ", "
      << text::sig4(out.target[1]) << ", " << text::sig4(out.target[2]) << "; Eq. 8 objective " << text::sig4(100 * out.nearest_objective)
      << " %)\n";
    log << "  " << w.str();
    std::fputs(w.str().c_str(), stderr);
  }
  write_result(dir / "ranges.toml", out, s.material);
  return out;
}

MaterialRanges read_found_ranges(const std::filesystem::path& ranges_toml) {
  ConfigFile doc = ConfigFile::load(ranges_toml);
  const ConfigTable f = doc.table("found");
  MaterialRanges r;
  r.young_min_Pa = f.require<double>("young_min");
  r.young_max_Pa = f.require<double>("young_max");
  r.young_log = f.require<bool>("young_log");
  r.bond_strength_min_Pa = f.require<double>("bond_strength_min");
  r.bond_strength_max_Pa = f.require<double>("bond_strength_max");
  r.bond_strength_log = f.require<bool>("bond_strength_log");
  if (!(r.young_min_Pa > 0.0 && r.young_max_Pa > r.young_min_Pa && r.bond_strength_min_Pa > 0.0 &&
        r.bond_strength_max_Pa > r.bond_strength_min_Pa))
    fail(ranges_toml.string(), "found", "inverted or non-positive ranges", "0 < min < max for young and bond_strength");
  return r;
}

std::filesystem::path probe_path(const std::filesystem::path& dir, std::int64_t index) {
  return dir / "probes" / ("probe_" + std::to_string(100000 + index).substr(1) + ".h5");
}

std::vector<SimulationRecord> read_probes(const std::filesystem::path& dir, const core::SimulationSettings& sim,
                                          std::int32_t material, const std::string& packing_hash) {
  const auto toml = dir / "ranges.toml";
  ConfigFile doc = ConfigFile::load(toml);
  const std::int64_t n = doc.root().require<std::int64_t>("n_probes");
  if (n < 0 || n > 100000) fail(toml.string(), "n_probes", std::to_string(n), "a count of probes");
  std::vector<SimulationRecord> probes;
  for (std::int64_t k = 0; k < n; ++k) {
    const auto path = probe_path(dir, k);
    if (!std::filesystem::exists(path))
      fail(path.string(), "probe " + std::to_string(k), "a missing file", "probe " + std::to_string(k) + " of " + toml.string());
    std::vector<double> params;
    {
      auto f = h5::File::open(path);
      params = f.read<double>("params");
    }
    if (params.size() != 2) fail(path.string(), "dataset params", std::to_string(params.size()) + " values", "2");
    probes.push_back(read_run_record(path, probe_identity(sim, material, params, packing_hash)));
    probes.back().index = k;
  }
  return probes;
}

std::vector<SimulationRecord> probes_inside(const std::vector<SimulationRecord>& probes, const MaterialRanges& r) {
  // Relative round-off allowance: a corner probe is the range's end itself
  const auto in = [](double v, double lo, double hi) { return v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12); };
  std::vector<SimulationRecord> out;
  for (const auto& p : probes) {
    if (!(p.params.size() == 2 && in(p.params[0], r.young_min_Pa, r.young_max_Pa) &&
          in(p.params[1], r.bond_strength_min_Pa, r.bond_strength_max_Pa)))
      continue;
    // A corner probed again in a later round (at its limits) is one simulation, one draw
    if (std::any_of(out.begin(), out.end(), [&](const SimulationRecord& q) { return q.params == p.params; })) continue;
    out.push_back(p);
  }
  return out;
}

}  // namespace drilos::pipeline
