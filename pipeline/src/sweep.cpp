// The sweep stage: draws, one simulation per draw (core::run_drainage + calib two-segment
// fit), per-run files for resume, and the assembled sweep.h5. No physics or statistics
// here: the simulation is core's, the fit is calib's.
#include "drilos/pipeline/sweep.hpp"

#include "drilos/pipeline/range_finding.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <limits>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/hash.hpp"
#include "drilos/base/random.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/calib/two_segment.hpp"
#include "drilos/core/dem.hpp"
#include "drilos/ml/dataset.hpp"
#include "drilos/pipeline/identity.hpp"
#include "drilos/pipeline/sweep_mpi.hpp"
#include "text_out.hpp"

namespace drilos::pipeline {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using text::num;

// Reads one material's range table ([sweep.matrix] or [sweep.coating]).
void read_ranges(const ConfigTable& t, MaterialRanges& r) {
  r.young_min_Pa = t.get("young_min", r.young_min_Pa);
  r.young_max_Pa = t.get("young_max", r.young_max_Pa);
  r.young_log = t.get<bool>("young_log", r.young_log);
  r.bond_strength_min_Pa = t.get("bond_strength_min", r.bond_strength_min_Pa);
  r.bond_strength_max_Pa = t.get("bond_strength_max", r.bond_strength_max_Pa);
  r.bond_strength_log = t.get<bool>("bond_strength_log", r.bond_strength_log);
}

// One range check: finite, lower < upper, positive (stiffness and strength are).
void check_range(const std::string& where, const std::string& key, double lo, double hi) {
  if (!std::isfinite(lo) || !(lo > 0.0))
    fail(where, key + "_min", num(lo), "a finite value > 0 Pa");
  if (!std::isfinite(hi) || !(hi > lo))
    fail(where, key + "_max", num(hi), "a finite value > " + key + "_min = " + num(lo) + " Pa");
}

std::string run_file_name(std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run_%05lld.h5", static_cast<long long>(index));
  return buf;
}

// Per-run file: everything sweep.h5 needs about one draw.
void write_run_file(const std::filesystem::path& path, const SimulationRecord& r,
                    const std::string& identity, const std::string& identity_text) {
  AtomicFile out(path);
  {
    auto f = h5::File::create(out.temp_path());
    f.set_attr("/", "identity", identity);
    if (!identity_text.empty()) f.set_attr("/", "identity_text", identity_text);  // what changed, when a resume is refused
    f.set_attr("/", "index", r.index);
    f.set_attr("/", "status", static_cast<std::int64_t>(r.status));
    f.set_attr("/", "reason", r.reason);
    f.write("params", r.params, "Pa");
    const std::vector<double> macro = {r.a, r.b, r.c, r.x_star, r.se_a, r.se_b, r.se_c, r.r2};
    f.write("macro", macro);
    f.set_attr("macro", "columns", "a_per_Pa,b_per_Pa,c,x_star_Pa,se_a_per_Pa,se_b_per_Pa,se_c,r2");
    if (!r.pc.empty()) {
      f.write("pc", r.pc, "Pa");
      f.write("strain", r.strain, "1");
      f.write("saturation", r.saturation, "1");
    }
    const std::vector<std::int64_t> cracks(r.cracks.begin(), r.cracks.end());
    f.write("cracks", cracks);
    f.set_attr("cracks", "columns", "tensile_matrix,tensile_coating,shear_matrix,shear_coating");
    f.set_attr("/", "crack_area_m2", r.crack_area);
    f.set_attr("/", "n_unconverged", r.n_unconverged);
    f.set_attr("/", "dt_halvings", r.dt_halvings);
    f.close();
  }
  out.commit();
}

// Reads a run file back; `identity` must match (else throws naming the file).
SimulationRecord read_run_file(const std::filesystem::path& path, const std::string& identity,
                               const std::string& identity_text) {
  auto f = h5::File::open(path);
  const std::string id = f.attr_string("/", "identity");
  if (id != identity) {
    // Name the keys that differ when the file records its settings (files of older sweeps do not)
    std::string changed;
    if (!identity_text.empty() && f.has_attr("/", "identity_text")) {
      Identity now, then;
      now.add_toml(identity_text);
      then.add_toml(f.attr_string("/", "identity_text"));
      changed = "; changed: " + now.differences(then);
    }
    fail(path.string(), "attribute identity", id + changed,
         identity + " (this run belongs to another sweep: other packing, settings or draws; "
                    "restore them, remove the sweep folder or use another --out)");
  }
  SimulationRecord r;
  r.index = f.attr_int("/", "index");
  r.status = static_cast<RunStatus>(f.attr_int("/", "status"));
  r.reason = f.attr_string("/", "reason");
  r.params = f.read<double>("params");
  const auto m = f.read<double>("macro");
  if (m.size() != 8) fail(path.string(), "dataset macro", std::to_string(m.size()) + " values", "8");
  r.a = m[0], r.b = m[1], r.c = m[2], r.x_star = m[3], r.se_a = m[4], r.se_b = m[5], r.se_c = m[6],
  r.r2 = m[7];
  if (f.exists("pc")) {
    r.pc = f.read<double>("pc");
    r.strain = f.read<double>("strain");
    r.saturation = f.read<double>("saturation");
  }
  const auto c = f.read<std::int64_t>("cracks");
  for (std::size_t k = 0; k < 4 && k < c.size(); ++k) r.cracks[k] = c[k];
  r.crack_area = f.attr_double("/", "crack_area_m2");
  r.n_unconverged = f.attr_int("/", "n_unconverged");
  r.dt_halvings = f.has_attr("/", "dt_halvings") ? f.attr_int("/", "dt_halvings") : 0;  // (older files: none)
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------

std::string MicroParameter::name() const { return std::string(material_name(material)) + "_" + key() + "_Pa"; }

const char* MicroParameter::key() const { return quantity == MicroQuantity::young ? "young" : "bond_strength"; }

double& MicroParameter::in(core::SimulationSettings& s) const {
  if (s.materials.size() <= static_cast<std::size_t>(material)) s.materials.resize(static_cast<std::size_t>(material) + 1);
  auto& m = s.materials[static_cast<std::size_t>(material)];
  return quantity == MicroQuantity::young ? m.young_Pa : m.bond_strength_Pa;
}

MicroParameter MicroParameter::parse(const std::string& name, const std::string& where) {
  for (const std::int32_t m : {core::kMatrix, core::kCoating})
    for (const MicroQuantity q : {MicroQuantity::young, MicroQuantity::bond_strength})
      if (const MicroParameter p{m, q}; p.name() == name) return p;
  fail(where, "parameter '" + name + "'", "an unknown micro parameter",
       "matrix_young_Pa, matrix_bond_strength_Pa, coating_young_Pa or coating_bond_strength_Pa");
}

std::array<MicroParameter, 2> varied_parameters(std::int32_t material) {
  return {MicroParameter{material, MicroQuantity::young}, MicroParameter{material, MicroQuantity::bond_strength}};
}

double ParameterRange::value(double u) const {
  // Linear: lo + u (hi − lo); log: lo (hi/lo)^u (uniform in ln x)
  if (log_scale) return std::exp(std::log(lower) + u * (std::log(upper) - std::log(lower)));
  return lower + u * (upper - lower);
}

Sampling sampling_from_string(const std::string& name, const std::string& where) {
  if (name == "latin_hypercube" || name == "lhs") return Sampling::latin_hypercube;
  if (name == "uniform") return Sampling::uniform;
  fail(where, "sampling", "'" + name + "'", "latin_hypercube or uniform");
}

const char* to_string(Sampling s) { return s == Sampling::uniform ? "uniform" : "latin_hypercube"; }

std::int32_t material_from_name(const std::string& name, const std::string& where) {
  if (name == "matrix") return core::kMatrix;
  if (name == "coating" || name == "coated") return core::kCoating;
  fail(where, "material", "'" + name + "'", "matrix or coating");
}

const char* material_name(std::int32_t material) { return material == core::kCoating ? "coating" : "matrix"; }

SweepSettings read_sweep_settings(const ConfigTable& t) {
  SweepSettings s;
  const std::string where = t.source() + ": [" + t.prefix() + "]";
  // [sweep.range_finding] belongs to the pipeline's range finding stage; read (validated and
  // marked) here too, so that every stage's executable accepts a whole preset
  (void)read_range_finding_settings(t.sub("range_finding"));
  s.n_simulations = t.get<std::int64_t>("n_simulations", s.n_simulations);
  if (s.n_simulations < 1) t.fail("n_simulations", std::to_string(s.n_simulations), "an integer ≥ 1");
  const std::int64_t seed = t.get<std::int64_t>("seed", static_cast<std::int64_t>(s.seed));
  if (seed < 0) t.fail("seed", std::to_string(seed), "an integer ≥ 0");
  s.seed = static_cast<std::uint64_t>(seed);
  const std::string sampling = t.get<std::string>("sampling", to_string(s.sampling));
  if (sampling != "latin_hypercube" && sampling != "lhs" && sampling != "uniform")
    t.fail("sampling", "'" + sampling + "'", "latin_hypercube or uniform");
  s.sampling = sampling_from_string(sampling, where);
  const std::int64_t jobs = t.get<std::int64_t>("jobs", s.jobs);
  if (jobs < 0 || jobs > 1024) t.fail("jobs", std::to_string(jobs), "0 (all cores) … 1024");
  s.jobs = static_cast<int>(jobs);
  const std::string material = t.get<std::string>("material", material_name(s.material));
  if (material != "matrix" && material != "coating" && material != "coated")
    t.fail("material", "'" + material + "'", "matrix or coating");
  s.material = material_from_name(material, where);
  s.x_star_min_Pa = t.get("x_star_min", s.x_star_min_Pa);
  s.x_star_max_Pa = t.get("x_star_max", s.x_star_max_Pa);
  const std::int64_t mp = t.get<std::int64_t>("min_points_per_segment", s.min_points_per_segment);
  if (mp < 2) t.fail("min_points_per_segment", std::to_string(mp), "an integer ≥ 2");
  s.min_points_per_segment = static_cast<int>(mp);
  read_ranges(t.sub("matrix"), s.matrix);
  read_ranges(t.sub("coating"), s.coating);
  // Range checks name the file and the full key
  const std::string file = t.source();
  check_range(file, "key '" + t.prefix() + ".matrix.young", s.matrix.young_min_Pa, s.matrix.young_max_Pa);
  check_range(file, "key '" + t.prefix() + ".matrix.bond_strength", s.matrix.bond_strength_min_Pa,
              s.matrix.bond_strength_max_Pa);
  check_range(file, "key '" + t.prefix() + ".coating.young", s.coating.young_min_Pa, s.coating.young_max_Pa);
  check_range(file, "key '" + t.prefix() + ".coating.bond_strength", s.coating.bond_strength_min_Pa,
              s.coating.bond_strength_max_Pa);
  if (!(s.x_star_max_Pa > s.x_star_min_Pa)) t.fail("x_star_max", num(s.x_star_max_Pa), "> x_star_min");
  return s;
}

void validate(const SweepSettings& s, const std::string& where) {
  if (s.n_simulations < 1) fail(where, "n_simulations", std::to_string(s.n_simulations), "≥ 1");
  if (s.jobs < 0) fail(where, "jobs", std::to_string(s.jobs), "≥ 0");
  check_range(where, "matrix.young", s.matrix.young_min_Pa, s.matrix.young_max_Pa);
  check_range(where, "matrix.bond_strength", s.matrix.bond_strength_min_Pa, s.matrix.bond_strength_max_Pa);
  check_range(where, "coating.young", s.coating.young_min_Pa, s.coating.young_max_Pa);
  check_range(where, "coating.bond_strength", s.coating.bond_strength_min_Pa, s.coating.bond_strength_max_Pa);
  if (s.material != core::kMatrix && s.material != core::kCoating)
    fail(where, "material", std::to_string(s.material), "matrix or coating");
}

std::string sweep_settings_toml(const SweepSettings& s) {
  // Hashed into every run file's identity: text::identity_num keeps the form of earlier sweeps
  std::ostringstream o;
  auto ranges = [&](const char* name, const MaterialRanges& r) {
    o << "[sweep." << name << "]\n"
      << "young_min = " << text::identity_num(r.young_min_Pa) << "\nyoung_max = " << text::identity_num(r.young_max_Pa)
      << "\nyoung_log = " << (r.young_log ? "true" : "false")
      << "\nbond_strength_min = " << text::identity_num(r.bond_strength_min_Pa)
      << "\nbond_strength_max = " << text::identity_num(r.bond_strength_max_Pa)
      << "\nbond_strength_log = " << (r.bond_strength_log ? "true" : "false") << "\n";
  };
  o << "[sweep]\nn_simulations = " << s.n_simulations << "\nseed = " << s.seed << "\nsampling = \""
    << to_string(s.sampling) << "\"\njobs = " << s.jobs << "\nmaterial = \"" << material_name(s.material)
    << "\"\nx_star_min = " << text::identity_num(s.x_star_min_Pa) << "\nx_star_max = " << text::identity_num(s.x_star_max_Pa)
    << "\nmin_points_per_segment = " << s.min_points_per_segment << "\n";
  ranges("matrix", s.matrix);
  ranges("coating", s.coating);
  return o.str();
}

std::vector<ParameterRange> sweep_ranges(const SweepSettings& s) {
  const MaterialRanges& r = s.material == core::kCoating ? s.coating : s.matrix;
  const auto ids = varied_parameters(s.material);
  return {ParameterRange{ids[0].name(), "Pa", r.young_min_Pa, r.young_max_Pa, r.young_log},
          ParameterRange{ids[1].name(), "Pa", r.bond_strength_min_Pa, r.bond_strength_max_Pa,
                         r.bond_strength_log}};
}

// ---------------------------------------------------------------------------------------
// Draws
// ---------------------------------------------------------------------------------------

std::vector<std::vector<double>> draw_unit(std::int64_t n, int dims, std::uint64_t seed, Sampling sampling) {
  std::vector<std::vector<double>> u(static_cast<std::size_t>(n), std::vector<double>(dims));
  if (sampling == Sampling::uniform) {
    // Point i from its own stream: draws do not depend on n (a longer sweep extends a shorter one)
    for (std::int64_t i = 0; i < n; ++i) {
      Rng rng(derive_seed(seed, static_cast<std::uint64_t>(i)));
      for (int d = 0; d < dims; ++d) u[i][d] = rng.uniform();
    }
    return u;
  }
  // Latin hypercube (McKay et al. 1979): per dimension a seeded permutation of the n strata,
  // one uniform point inside each stratum
  for (int d = 0; d < dims; ++d) {
    Rng rng(derive_seed(seed, 0x4c48530000ull + static_cast<std::uint64_t>(d)));
    std::vector<std::int64_t> perm(static_cast<std::size_t>(n));
    std::iota(perm.begin(), perm.end(), 0);
    for (std::int64_t i = n - 1; i > 0; --i)  // Fisher–Yates
      std::swap(perm[i], perm[rng.below(static_cast<std::uint64_t>(i + 1))]);
    for (std::int64_t i = 0; i < n; ++i)
      u[i][d] = (static_cast<double>(perm[i]) + rng.uniform()) / static_cast<double>(n);
  }
  return u;
}

std::vector<std::vector<double>> draw_parameters(const SweepSettings& s) {
  const auto ranges = sweep_ranges(s);
  auto u = draw_unit(s.n_simulations, static_cast<int>(ranges.size()), s.seed, s.sampling);
  for (auto& row : u)
    for (std::size_t d = 0; d < ranges.size(); ++d) row[d] = ranges[d].value(row[d]);
  return u;
}

// ---------------------------------------------------------------------------------------
// One simulation
// ---------------------------------------------------------------------------------------

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::ok: return "ok";
    case RunStatus::run_failed: return "run_failed";
    case RunStatus::fit_failed: return "fit_failed";
  }
  return "?";
}

core::SimulationSettings settings_for_draw(const core::SimulationSettings& base, std::int32_t material,
                                           const std::vector<double>& params) {
  core::SimulationSettings s = base;
  const auto ids = varied_parameters(material);
  for (std::size_t k = 0; k < ids.size(); ++k) ids[k].in(s) = params.at(k);
  return s;
}

core::RunResult run_with_smaller_steps(core::SimulationSettings settings,
                                       const std::function<core::RunResult(const core::SimulationSettings&)>& run,
                                       std::int64_t& halvings) {
  halvings = 0;
  for (;;) {
    try {
      return run(settings);
    } catch (const core::DemHealthError&) {
      if (halvings >= kMaxDtHalvings || settings.dem.fixed_dt_s > 0.0) throw;
      settings.dem.dt_safety *= 0.5;
      ++halvings;
    }
  }
}

std::string dt_halving_note(std::int64_t halvings) {
  if (halvings <= 0) return "";
  return std::string(" (begun again with a halved time step") + (halvings > 1 ? ", twice)" : ")");
}

SimulationRecord run_one(const core::Packing& packing, const core::SimulationSettings& base,
                         const SweepSettings& s, std::int64_t index, const std::vector<double>& params) {
  SimulationRecord r;
  r.index = index;
  r.params = params;
  r.a = r.b = r.c = r.x_star = r.se_a = r.se_b = r.se_c = r.r2 = kNaN;
  const auto t0 = std::chrono::steady_clock::now();
  // The drainage run (core), begun again with a smaller time step on an exploding motion; a
  // throw is a failed run, recorded with its message
  core::RunResult run;
  try {
    run = run_with_smaller_steps(
        settings_for_draw(base, s.material, params),
        [&](const core::SimulationSettings& set) { return core::run_drainage(packing, set, core::RunOptions{}); },
        r.dt_halvings);
  } catch (const std::exception& e) {
    r.status = RunStatus::run_failed;
    r.reason = e.what();
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  // The curve and what it did to the packing
  for (const auto& st : run.steps) {
    r.pc.push_back(st.pc);
    r.strain.push_back(st.strain);
    r.saturation.push_back(st.saturation);
    if (!st.converged) ++r.n_unconverged;
  }
  if (!run.steps.empty()) {
    r.cracks = run.steps.back().cracks_cum;
    r.crack_area = run.steps.back().crack_area_cum;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!run.completed) {
    r.status = RunStatus::run_failed;
    r.reason = "run stopped after " + std::to_string(run.steps.size()) + " of " +
               std::to_string(base.drainage.pc_steps.size()) + " pressure steps";
    return r;
  }
  // Two-segment fit of true strain vs pressure head (calib)
  try {
    calib::TwoSegmentSettings fs;
    fs.min_points_per_segment = s.min_points_per_segment;
    fs.x_star_min = s.x_star_min_Pa;
    fs.x_star_max = s.x_star_max_Pa;
    fs.source = "simulation " + std::to_string(index);
    const auto fit = calib::fit_two_segment(r.pc, r.strain, fs);
    if (!std::isfinite(fit.a) || !std::isfinite(fit.b) || !std::isfinite(fit.c) || !std::isfinite(fit.x_star))
      throw Error("simulation " + std::to_string(index) + ": two-segment fit: found a=" + num(fit.a) +
                  " b=" + num(fit.b) + " c=" + num(fit.c) + " x*=" + num(fit.x_star) +
                  ", expected finite values (a flat or single-line curve)");
    r.a = fit.a, r.b = fit.b, r.c = fit.c, r.x_star = fit.x_star;
    r.se_a = fit.se_a, r.se_b = fit.se_b, r.se_c = fit.se_c, r.r2 = fit.r2;
  } catch (const std::exception& e) {
    r.status = RunStatus::fit_failed;
    r.reason = e.what();
  }
  return r;
}

// ---------------------------------------------------------------------------------------
// The sweep
// ---------------------------------------------------------------------------------------

void write_run_record(const std::filesystem::path& path, const SimulationRecord& r, const std::string& identity) {
  write_run_file(path, r, identity, "");
}
SimulationRecord read_run_record(const std::filesystem::path& path, const std::string& identity) {
  return read_run_file(path, identity, "");
}

std::string sweep_identity_text(const core::SimulationSettings& sim, const SweepSettings& s,
                                const std::string& packing_hash) {
  // Everything that changes a run's result, and nothing that does not (jobs)
  SweepSettings key = s;
  key.jobs = 0;
  core::SimulationSettings sk = sim;
  sk.dem.n_threads = 1;
  return core::settings_toml(sk) + "\n" + sweep_settings_toml(key) + "\npacking " + packing_hash;
}

std::string sweep_identity(const core::SimulationSettings& sim, const SweepSettings& s,
                           const std::string& packing_hash) {
  const std::string text = sweep_identity_text(sim, s, packing_hash);
  Hasher h;
  h.bytes(text.data(), text.size());
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h.digest()));
  return buf;
}

std::vector<std::string> run_on_fresh_threads(int jobs, std::size_t n, const std::function<void(std::size_t)>& body) {
  int j = jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  j = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(j), std::max<std::size_t>(1, n)));
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::vector<std::string> errors;
  auto worker = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < n;) {
      // Each call on a fresh thread: per-thread library state (CGAL's default random
      // generator, OpenMP settings) starts the same for every call, so a result does not
      // depend on which calls ran before it in this process (resume, jobs)
      std::string error;
      std::thread fresh([&] {
        omp_set_num_threads(1);  // any OpenMP region inside stays on this thread
        try {
          body(k);
        } catch (const std::exception& e) {
          error = e.what();
        }
      });
      fresh.join();
      if (!error.empty()) {  // e.g. a file we could not write: stop the others
        std::lock_guard<std::mutex> lock(error_mutex);
        errors.push_back(error);
        next.store(n);
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int w = 0; w < j; ++w) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  return errors;
}

SweepResult run_sweep(const core::Packing& packing, const core::SimulationSettings& sim_in,
                      const SweepSettings& s, const SweepOptions& options) {
  validate(s);
  core::validate(sim_in);
  if (packing.position.empty()) fail(options.packing_source, "packing", "no particles", "a non-empty packing");
  if (s.material == core::kCoating &&
      std::find(packing.material.begin(), packing.material.end(), core::kCoating) == packing.material.end())
    fail(options.packing_source, "[sweep] material", "coating, but the packing has no coating particle",
         "a coated packing (packing_coated.h5)");
  // One DEM thread per simulation: results do not depend on the number of jobs
  core::SimulationSettings sim = sim_in;
  sim.dem.n_threads = 1;
  const std::string identity = sweep_identity(sim, s, options.packing_hash);
  const std::string identity_text = sweep_identity_text(sim, s, options.packing_hash) + "\n[input]\npacking = " + options.packing_hash;
  const auto draws = draw_parameters(s);
  const auto runs_dir = options.sweep_dir / "runs";
  std::filesystem::create_directories(runs_dir);

  // Resume: every run file of this sweep is taken as it is
  const std::size_t n = draws.size();
  std::vector<SimulationRecord> records(n);
  std::vector<char> done(n, 0);
  for (std::size_t i = 0; i < n && options.assigned == nullptr; ++i) {
    const auto path = runs_dir / run_file_name(static_cast<std::int64_t>(i));
    if (!std::filesystem::exists(path)) continue;
    records[i] = read_run_file(path, identity, identity_text);
    if (records[i].params != draws[i])
      fail(path.string(), "dataset params", "other values than draw " + std::to_string(i), "the sweep's draw");
    done[i] = 1;
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < n; ++i)
    if (!done[i]) todo.push_back(i);
  if (options.stop_after >= 0 && todo.size() > static_cast<std::size_t>(options.stop_after))
    todo.resize(static_cast<std::size_t>(options.stop_after));
  // MPI: rank 0 shares the remaining draws out over the ranks (sweep_mpi.cpp)
  todo = options.assigned ? *options.assigned : mpi::share_draws(todo, sim, s, identity, options);

  // Workers over the remaining draws; each run file is written at once
  std::atomic<std::int64_t> finished{0};
  std::mutex io_mutex;
  std::vector<std::string> errors = run_on_fresh_threads(s.jobs, todo.size(), [&](std::size_t k) {
    const std::size_t i = todo[k];
    SimulationRecord r = run_one(packing, sim, s, static_cast<std::int64_t>(i), draws[i]);
    write_run_file(runs_dir / run_file_name(static_cast<std::int64_t>(i)), r, identity, identity_text);
    const std::int64_t f = ++finished;
    if (!options.quiet) {
      std::lock_guard<std::mutex> lock(io_mutex);
      const std::string halved = dt_halving_note(r.dt_halvings);
      std::fprintf(stderr, "sweep %s: %lld/%zu  #%zu E=%.4g Pa σt=%.4g Pa  %s  a=%.3g b=%.3g c=%.3g  %.1f s%s%s%s\n",
                   material_name(s.material), static_cast<long long>(f), todo.size(), i, r.params[0],
                   r.params[1], to_string(r.status), r.a, r.b, r.c, r.seconds, halved.c_str(),
                   r.reason.empty() ? "" : "  ", r.reason.substr(0, 160).c_str());
    }
    records[i] = std::move(r);
    done[i] = 1;
  });
  const std::int64_t n_run_elsewhere = options.assigned ? 0 : mpi::collect_shares(errors);
  if (!errors.empty()) throw Error(errors.front());
  if (options.assigned) {
    SweepResult share;
    share.n_run_now = finished.load();
    return share;
  }
  // The other ranks' simulations, from their run files
  for (std::size_t i = 0; i < n && mpi::size() > 1; ++i) {
    const auto path = runs_dir / run_file_name(static_cast<std::int64_t>(i));
    if (done[i] || !std::filesystem::exists(path)) continue;
    records[i] = read_run_file(path, identity, identity_text);
    done[i] = 1;
  }

  // Assemble sweep.h5 when every draw is finished
  SweepResult result;
  result.n_run_now = finished.load() + n_run_elsewhere;
  for (std::size_t i = 0; i < n; ++i) {
    if (!done[i]) continue;
    if (records[i].status == RunStatus::ok) ++result.n_ok;
    else ++result.n_failed;
    result.records.push_back(records[i]);
  }
  result.complete = result.records.size() == n;
  // The reused simulations (range-finding probes) after the sampled draws
  const auto ranges = sweep_ranges(s);
  for (std::size_t k = 0; k < options.reused.size() && result.complete; ++k) {
    SimulationRecord r = options.reused[k];
    for (std::size_t j = 0; j < ranges.size(); ++j)
      if (j >= r.params.size() || !(r.params[j] >= ranges[j].lower * (1 - 1e-12) && r.params[j] <= ranges[j].upper * (1 + 1e-12)))
        fail(options.sweep_dir.string(), "reused simulation " + std::to_string(k),
             ranges[j].name + " = " + (j < r.params.size() ? std::to_string(r.params[j]) : std::string("missing")),
             "a value inside the sweep's range");
    r.index = static_cast<std::int64_t>(n + k);
    if (r.status == RunStatus::ok) ++result.n_ok;
    else ++result.n_failed;
    result.records.push_back(std::move(r));
  }
  if (result.complete) {
    result.sweep_file = options.sweep_dir / "sweep.h5";
    SweepSettings recorded = s;
    recorded.jobs = 0;  // the file must not depend on the number of jobs
    const std::string provenance = "packing " + options.packing_source + " (hash " + options.packing_hash +
                                   ")\n" + sweep_settings_toml(recorded) + core::settings_toml(sim);
    write_sweep_file(result.sweep_file, result.records, s, identity, provenance);
  }
  return result;
}

// ---------------------------------------------------------------------------------------
// sweep.h5
// ---------------------------------------------------------------------------------------

void write_sweep_file(const std::filesystem::path& path, const std::vector<SimulationRecord>& records,
                      const SweepSettings& s, const std::string& identity, const std::string& provenance) {
  const auto ranges = sweep_ranges(s);
  const std::size_t p = ranges.size(), n = records.size();
  std::vector<std::string> input_names, input_units;
  for (const auto& r : ranges) input_names.push_back(r.name), input_units.push_back(r.unit);
  const std::vector<std::string> output_names = {"a", "b", "c", "x_star"};
  const std::vector<std::string> output_units = {"1/Pa", "1/Pa", "1", "Pa"};
  // Training rows: successful simulations only
  std::vector<std::int64_t> run_index;
  for (const auto& r : records)
    if (r.status == RunStatus::ok) run_index.push_back(r.index);
  ml::Dataset training;
  training.input_names = input_names;
  training.output_names = output_names;
  training.X.resize(static_cast<Eigen::Index>(run_index.size()), static_cast<Eigen::Index>(p));
  training.Y.resize(static_cast<Eigen::Index>(run_index.size()), 4);
  Eigen::Index row = 0;
  for (const auto& r : records) {
    if (r.status != RunStatus::ok) continue;
    for (std::size_t j = 0; j < p; ++j) training.X(row, static_cast<Eigen::Index>(j)) = r.params[j];
    training.Y.row(row++) << r.a, r.b, r.c, r.x_star;
  }
  // All draws, with status, reason, curve (NaN-padded to the longest) and cracks
  std::size_t n_steps = 0;
  const SimulationRecord* longest = nullptr;
  for (const auto& r : records)
    if (r.pc.size() > n_steps) n_steps = r.pc.size(), longest = &r;
  std::vector<double> params, macro, strain(n * n_steps, kNaN), sat(n * n_steps, kNaN), area;
  std::vector<std::int32_t> status;
  std::vector<std::int64_t> index, cracks, unconverged, halvings, steps, probe;
  std::vector<std::string> reason;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& r = records[i];
    params.insert(params.end(), r.params.begin(), r.params.end());
    macro.insert(macro.end(), {r.a, r.b, r.c, r.x_star, r.se_a, r.se_b, r.se_c, r.r2});
    status.push_back(static_cast<std::int32_t>(r.status));
    index.push_back(r.index);
    probe.push_back(r.probe);
    reason.push_back(r.reason.empty() ? "-" : r.reason);
    cracks.insert(cracks.end(), r.cracks.begin(), r.cracks.end());
    area.push_back(r.crack_area);
    unconverged.push_back(r.n_unconverged);
    halvings.push_back(r.dt_halvings);
    steps.push_back(static_cast<std::int64_t>(r.pc.size()));
    for (std::size_t k = 0; k < r.strain.size(); ++k) strain[i * n_steps + k] = r.strain[k], sat[i * n_steps + k] = r.saturation[k];
  }
  AtomicFile out(path);
  {
    auto f = h5::File::create(out.temp_path());
    // The training rows in ml's layout, by ml's writer (docs/formats.md §4.2)
    const std::size_t n_ok = run_index.size();
    ml::write_sweep_block(f, training, "Pa", "1/Pa,1/Pa,1,Pa");
    if (n_ok > 0) f.write("run_index", run_index);
    f.write_strings("input_units", input_units);
    f.write_strings("output_units", output_units);
    // Ranges the draws came from (the inversion's bounds)
    std::vector<double> lo, hi;
    std::vector<std::int32_t> lg;
    for (const auto& r : ranges) lo.push_back(r.lower), hi.push_back(r.upper), lg.push_back(r.log_scale ? 1 : 0);
    f.write("ranges/lower", lo, "Pa");
    f.write("ranges/upper", hi, "Pa");
    f.write("ranges/log_scale", lg);
    // Every draw
    f.write("draws/index", index);
    f.write("draws/params", params.data(), {n, p}, "Pa");
    f.write("draws/status", status);
    f.set_attr("draws/status", "meaning", "0 ok, 1 run failed, 2 fit failed");
    f.write_strings("draws/reason", reason);
    f.write("draws/macro", macro.data(), {n, 8});
    f.set_attr("draws/macro", "columns", "a_per_Pa,b_per_Pa,c,x_star_Pa,se_a_per_Pa,se_b_per_Pa,se_c,r2");
    f.write("draws/cracks", cracks.data(), {n, 4});
    f.set_attr("draws/cracks", "columns", "tensile_matrix,tensile_coating,shear_matrix,shear_coating");
    f.write("draws/crack_area", area, "m2");
    f.write("draws/n_unconverged", unconverged);
    f.write("draws/dt_halvings", halvings);
    f.set_attr("draws/dt_halvings", "meaning", "times the run was begun again with half the DEM time step's safety factor");
    f.write("draws/n_steps", steps);
    f.write("draws/probe", probe);
    f.set_attr("draws/probe", "meaning", "range-finding probe this draw reuses (ranges/probes/probe_NNNNN.h5), -1: sampled");
    if (longest != nullptr) {
      f.write("curves/pc", longest->pc, "Pa");
      f.write("curves/strain", strain.data(), {n, n_steps}, "1");
      f.write("curves/saturation", sat.data(), {n, n_steps}, "1");
    }
    f.set_attr("/", "identity", identity);
    f.set_attr("/", "seed", static_cast<std::int64_t>(s.seed));
    f.set_attr("/", "sampling", to_string(s.sampling));
    f.set_attr("/", "material", material_name(s.material));
    f.set_attr("/", "n_simulations", static_cast<std::int64_t>(n));
    f.set_attr("/", "n_ok", static_cast<std::int64_t>(n_ok));
    f.set_attr("/", "provenance", provenance);
    f.close();
  }
  out.commit();
}

std::vector<SimulationRecord> read_sweep_records(const std::filesystem::path& path) {
  auto f = h5::File::open(path);
  h5::Shape shp;
  const auto params = f.read<double>("draws/params", &shp);
  const std::size_t n = shp.at(0), p = shp.size() > 1 ? shp[1] : 1;
  const auto macro = f.read<double>("draws/macro");
  const auto status = f.read<std::int32_t>("draws/status");
  const auto index = f.read<std::int64_t>("draws/index");
  const auto reason = f.read_strings("draws/reason");
  const auto cracks = f.read<std::int64_t>("draws/cracks");
  const auto area = f.read<double>("draws/crack_area");
  const auto unconverged = f.read<std::int64_t>("draws/n_unconverged");
  std::vector<double> pc, strain, sat;
  const auto steps = f.read<std::int64_t>("draws/n_steps");
  const auto probe = f.exists("draws/probe") ? f.read<std::int64_t>("draws/probe") : std::vector<std::int64_t>(n, -1);
  const auto halvings =
      f.exists("draws/dt_halvings") ? f.read<std::int64_t>("draws/dt_halvings") : std::vector<std::int64_t>(n, 0);
  if (f.exists("curves/pc")) {
    pc = f.read<double>("curves/pc");
    strain = f.read<double>("curves/strain");
    sat = f.read<double>("curves/saturation");
  }
  std::vector<SimulationRecord> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    auto& r = out[i];
    r.index = index[i];
    r.params.assign(params.begin() + i * p, params.begin() + (i + 1) * p);
    r.status = static_cast<RunStatus>(status[i]);
    r.reason = reason[i] == "-" ? "" : reason[i];
    const double* m = &macro[i * 8];
    r.a = m[0], r.b = m[1], r.c = m[2], r.x_star = m[3], r.se_a = m[4], r.se_b = m[5], r.se_c = m[6], r.r2 = m[7];
    for (int k = 0; k < 4; ++k) r.cracks[k] = cracks[i * 4 + k];
    r.crack_area = area[i];
    r.n_unconverged = unconverged[i];
    r.probe = i < probe.size() ? probe[i] : -1;
    r.dt_halvings = i < halvings.size() ? halvings[i] : 0;
    for (std::size_t k = 0; k < pc.size() && static_cast<std::int64_t>(k) < steps[i]; ++k) {
      r.pc.push_back(pc[k]);
      r.strain.push_back(strain[i * pc.size() + k]);
      r.saturation.push_back(sat[i * pc.size() + k]);
    }
  }
  return out;
}

std::vector<ParameterRange> read_sweep_ranges(const std::filesystem::path& path) {
  auto f = h5::File::open(path);
  const auto names = f.read_strings("input_names");
  const auto units = f.read_strings("input_units");
  const auto lo = f.read<double>("ranges/lower"), hi = f.read<double>("ranges/upper");
  const auto lg = f.read<std::int32_t>("ranges/log_scale");
  if (units.size() != names.size() || lo.size() != names.size() || hi.size() != names.size() || lg.size() != names.size())
    fail(path.string(), "ranges", "other lengths than input_names (" + std::to_string(names.size()) + ")",
         "one range per input");
  std::vector<ParameterRange> out;
  for (std::size_t i = 0; i < names.size(); ++i) out.push_back({names[i], units[i], lo[i], hi[i], lg[i] != 0});
  return out;
}

std::int64_t read_sweep_n_ok(const std::filesystem::path& path) {
  auto f = h5::File::open(path);
  return f.has_attr("/", "n_ok") ? f.attr_int("/", "n_ok") : 0;
}

}  // namespace drilos::pipeline
