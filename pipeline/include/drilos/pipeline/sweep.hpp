#pragma once
// The sweep stage (seed §2.6, docs/physics.md §8): N drainage simulations of one packing with the
// micro parameters (particle stiffness E, bond strength σt) of one material drawn in their
// ranges, the other material's parameters fixed; each simulation's strain–pressure curve is
// reduced to the macro parameters a, b, c, x* by the two-segment fit (calib). The result,
// sweep.h5, is the training set of the forest (layout read by drilos::ml::read_sweep).
//
//   SweepSettings s = read_sweep_settings(doc.table("sweep"));   // [sweep] of a preset
//   SweepResult r = run_sweep(packing, sim_settings, s, {.sweep_dir = "out/matrix/sweep"});
//
// Drawing: a Latin hypercube (default) or independent uniform draws on the unit square,
// from `seed` only, mapped to each range linearly or on a log scale. Draw i is the same
// whatever the number of jobs. Each finished simulation is written at once to
// sweep_dir/runs/run_NNNNN.h5 (atomically); a rerun skips every simulation whose file is
// there and belongs to this sweep (same packing, settings and draw), so an interrupted
// sweep resumes where it stopped, and sweep.h5 is assembled atomically at the end from the
// run files alone (identical to an uninterrupted sweep's).
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "drilos/core/drainage_run.hpp"
#include "drilos/core/packing_data.hpp"

namespace drilos {
class ConfigTable;
}

namespace drilos::pipeline {

// A micro parameter by what it is, not by its position or a name prefix: a material
// (core::kMatrix, core::kCoating) and a quantity. Its surrogate input name is
// "<material>_<quantity>_Pa" (e.g. matrix_young_Pa, coating_bond_strength_Pa).
enum class MicroQuantity { young, bond_strength };
struct MicroParameter {
  std::int32_t material = 0;
  MicroQuantity quantity = MicroQuantity::young;
  std::string name() const;                 // surrogate input name
  const char* key() const;                  // its key in [materials.<m>]: young, bond_strength
  double& in(core::SimulationSettings& s) const;  // the setting it is [Pa]
  // From a surrogate input name; throws drilos::Error naming `where` for any other name.
  static MicroParameter parse(const std::string& name, const std::string& where);
};

// The two micro parameters a sweep of `material` varies, in the order of its draws:
// (young, bond_strength).
std::array<MicroParameter, 2> varied_parameters(std::int32_t material);

// One varied micro parameter: its range in SI units and the scale it is drawn on.
struct ParameterRange {
  std::string name;        // surrogate input name, e.g. "matrix_young_Pa"
  std::string unit;        // "Pa"
  double lower = 0.0;      // [unit]
  double upper = 0.0;      // [unit]
  bool log_scale = false;  // draw ln(x) uniformly (ranges spanning decades)
  // Unit coordinate u ∈ [0, 1] → value (linear or geometric interpolation).
  double value(double u) const;
};

enum class Sampling { latin_hypercube, uniform };
Sampling sampling_from_string(const std::string& name, const std::string& where);
const char* to_string(Sampling s);

// The ranges of one material's micro parameters (paper §2.6 defaults).
struct MaterialRanges {
  double young_min_Pa = 6e6, young_max_Pa = 9e6;
  bool young_log = false;
  double bond_strength_min_Pa = 400.0, bond_strength_max_Pa = 1000.0;
  bool bond_strength_log = false;
};

struct SweepSettings {
  std::int64_t n_simulations = 100;         // [-] simulations of the stage
  std::uint64_t seed = 2024;                // [-] the draws depend on it only
  Sampling sampling = Sampling::latin_hypercube;
  int jobs = 1;                             // simulations at a time (one DEM thread each)
  std::int32_t material = 0;                // varied material: 0 matrix, 1 coating (kMatrix, kCoating)
  MaterialRanges matrix{};                  // paper: E 6e6–9e6 Pa, σt 400–1000 Pa
  MaterialRanges coating{.young_min_Pa = 6e6, .young_max_Pa = 22e6, .young_log = false,
                         .bond_strength_min_Pa = 2e5, .bond_strength_max_Pa = 1e14,
                         .bond_strength_log = true};  // paper: E 6e6–22e6 Pa, σt 2e5–1e14 Pa (log)
  double x_star_min_Pa = 0.0;               // [Pa] breakpoint search interval of the fit
  double x_star_max_Pa = 1e300;             // [Pa]
  int min_points_per_segment = 3;           // [-] points on each side of x* in the fit
};

// Reads a [sweep] table (missing keys keep their defaults); bad values (n ≤ 0, inverted or
// non-positive range, log range with lower ≤ 0, unknown material or sampling) throw
// drilos::Error naming the file and key. Unknown keys are left to ConfigFile::finish().
SweepSettings read_sweep_settings(const ConfigTable& sweep);
void validate(const SweepSettings& s, const std::string& where = "[sweep]");
// Settings as a [sweep] TOML table (provenance, the resume identity).
std::string sweep_settings_toml(const SweepSettings& s);
// Material id from "matrix" / "coating" (also "coated").
std::int32_t material_from_name(const std::string& name, const std::string& where);
const char* material_name(std::int32_t material);

// The two varied parameters of `s.material`: (young, bond_strength), in that order.
std::vector<ParameterRange> sweep_ranges(const SweepSettings& s);

// Draws: n_simulations × 2 parameter values (row-major, ranges' order), depending only on
// seed, sampling, n and the ranges. Latin hypercube: each dimension's n strata are hit once,
// a random point inside each stratum, strata paired by a seeded shuffle per dimension.
std::vector<std::vector<double>> draw_parameters(const SweepSettings& s);
// Unit-cube points behind draw_parameters (n × 2, in [0, 1)).
std::vector<std::vector<double>> draw_unit(std::int64_t n, int dims, std::uint64_t seed, Sampling sampling);

// The outcome of one simulation.
enum class RunStatus : std::int32_t { ok = 0, run_failed = 1, fit_failed = 2 };
const char* to_string(RunStatus s);

struct SimulationRecord {
  std::int64_t index = 0;                   // draw index
  std::vector<double> params;               // [unit] drawn values, ranges' order
  RunStatus status = RunStatus::ok;
  std::string reason;                       // why it failed ("" when ok)
  double a = 0, b = 0, c = 0, x_star = 0;   // [1/Pa], [1/Pa], [-], [Pa] (NaN when failed)
  double se_a = 0, se_b = 0, se_c = 0, r2 = 0;
  std::vector<double> pc;                   // [Pa] pressure steps finished
  std::vector<double> strain;               // [-] true strain at each
  std::vector<double> saturation;           // [-] Sw at each
  std::array<std::int64_t, 4> cracks{};     // cumulative cracks at the end (tensile m/c, shear m/c)
  double crack_area = 0;                    // [m²] cumulative
  std::int64_t n_unconverged = 0;           // pressure steps that hit the DEM step cap
  std::int64_t dt_halvings = 0;             // times the run was begun again with half the DEM
                                            // time step's safety factor (run_with_smaller_steps)
  double seconds = 0;                       // wall time (not stored in sweep.h5: files depend on seed only)
  std::int64_t probe = -1;                  // range-finding probe this draw is (−1: a sampled draw)
};

// The sim settings for draw `params` of material `material` (others unchanged).
core::SimulationSettings settings_for_draw(const core::SimulationSettings& base, std::int32_t material,
                                           const std::vector<double>& params);
// Runs `run` on `settings`; when it throws core::DemHealthError (a non-finite or exploding
// motion) and the time step is not fixed, begins it again with half the DEM time step's
// safety factor, at most kMaxDtHalvings times (docs/boundary-study.md § 9: at the soft end
// which runs stop moves with the trajectory, and half the factor ran every case tried).
// `halvings` counts the times; the last error is rethrown.
inline constexpr int kMaxDtHalvings = 2;
// " (begun again with a halved time step[, twice])" for a progress line; "" for none.
std::string dt_halving_note(std::int64_t halvings);
core::RunResult run_with_smaller_steps(core::SimulationSettings settings,
                                       const std::function<core::RunResult(const core::SimulationSettings&)>& run,
                                       std::int64_t& halvings);
// One simulation: run_drainage (through run_with_smaller_steps) + two-segment fit. Never
// throws for a failed run or fit: the failure is recorded in status and reason.
SimulationRecord run_one(const core::Packing& packing, const core::SimulationSettings& base,
                         const SweepSettings& s, std::int64_t index, const std::vector<double>& params);

// Runs body(k) for every k in [0, n) on `jobs` worker threads (0: all cores), each call on
// a fresh thread with one OpenMP thread, so that a result does not depend on which calls ran
// before it in this process. The first exception stops the calls not yet started; the
// messages are returned (empty: all ran). The sweep's draws and the range finding's probes.
std::vector<std::string> run_on_fresh_threads(int jobs, std::size_t n, const std::function<void(std::size_t)>& body);

struct SweepOptions {
  std::filesystem::path sweep_dir;          // runs/ and sweep.h5 go here
  std::string packing_hash;                 // identity of the packing (core::file_hash)
  std::string packing_source;               // provenance
  std::int64_t stop_after = -1;             // ≥ 0: stop after this many new simulations (tests)
  bool quiet = true;                        // progress lines on stderr when false
  // MPI rank > 0 (sweep_mpi.cpp): run exactly these draws, no resume scan, no sweep.h5
  const std::vector<std::size_t>* assigned = nullptr;
  // Finished simulations of these settings taken as draws after the sampled ones (indices
  // n_simulations, n_simulations + 1, …): the range finding's probes inside the ranges
  // (their `probe` field set). Each must lie inside the sweep's ranges.
  std::vector<SimulationRecord> reused{};
};

struct SweepResult {
  std::vector<SimulationRecord> records;    // all draws finished so far, by index
  std::int64_t n_ok = 0, n_failed = 0;
  std::int64_t n_run_now = 0;               // simulated in this call (rest were resumed)
  bool complete = false;                    // every draw finished and sweep.h5 written
  std::filesystem::path sweep_file;         // sweep_dir/sweep.h5 ("" unless complete)
};

// Runs (or resumes) the sweep. Throws drilos::Error if sweep_dir holds runs of another
// sweep (other packing, settings or draws) — naming the file — or on invalid settings.
SweepResult run_sweep(const core::Packing& packing, const core::SimulationSettings& sim,
                      const SweepSettings& s, const SweepOptions& options);

// One simulation's file (sweep_dir/runs/run_NNNNN.h5 layout), written atomically, and read
// back only when it carries `identity` (else drilos::Error naming the file).
void write_run_record(const std::filesystem::path& path, const SimulationRecord& r, const std::string& identity);
SimulationRecord read_run_record(const std::filesystem::path& path, const std::string& identity);

// The identity a run file must carry to be resumed (hash of packing, sim and sweep settings),
// and the text it hashes (stored in each run file, so a refusal names the changed keys).
std::string sweep_identity_text(const core::SimulationSettings& sim, const SweepSettings& s,
                                const std::string& packing_hash);
std::string sweep_identity(const core::SimulationSettings& sim, const SweepSettings& s,
                           const std::string& packing_hash);

// sweep.h5 (layout in docs/formats.md §5.1) from records (sorted by index); atomic. Its
// draws/probe dataset says which draws are reused range-finding probes (−1: sampled).
void write_sweep_file(const std::filesystem::path& path, const std::vector<SimulationRecord>& records,
                      const SweepSettings& s, const std::string& identity, const std::string& provenance);
// The records back from sweep.h5 (all draws, failed ones included).
std::vector<SimulationRecord> read_sweep_records(const std::filesystem::path& path);
// The ranges the draws of sweep.h5 came from (the inversion's bounds), and its count of
// successful simulations (the training rows). With write_sweep_file and read_sweep_records
// these are the pipeline's only readers of the layout; its training rows (inputs, outputs and
// their names) are written and read by ml (write_sweep_block, read_sweep_block/read_sweep).
std::vector<ParameterRange> read_sweep_ranges(const std::filesystem::path& path);
std::int64_t read_sweep_n_ok(const std::filesystem::path& path);

}  // namespace drilos::pipeline
