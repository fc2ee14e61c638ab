#pragma once
// The pipeline's stages after the sweep (seed §2.6, docs/physics.md §8), as library calls
// that the per-stage mains and the chaining command `drilos run` make in-process:
//   train       sweep.h5 → forest.h5 (one forest per output, 80/20 split, R², importances)
//   calibrate   forest.h5 + empirical (a, b, c mean ± se) → micro parameters (mean, ±se, cv)
//   resimulate  packing + calibrated micro parameters → run.h5/curve.csv + fitted a, b, c
// and run_pipeline, which chains pack → [matrix: sweep → train → calibrate → resimulate] →
// [coated: the same, matrix fixed at its calibrated values] → report, skipping every stage
// whose output already exists (each is written atomically, so existing = complete) and was
// made from the current settings and inputs: each stage records its identity (identity.hpp)
// in DIR/identity/<stage>.toml; a stage whose identity differs is redone, naming the keys
// that changed, except a sweep, whose simulations are refused (naming the keys) rather than
// overwritten. Every setting and the empirical rows are checked before the first stage, and
// the folder is locked (FolderLock) while the chain runs.
//
// Output folder of `drilos run --out DIR`:
//   DIR/packing.h5, DIR/packing_coated.h5             pack
//   DIR/<stage>/ranges/probes/*.h5, ranges.toml        ranges     (optional: [sweep.range_finding])
//   DIR/<stage>/sweep/runs/run_NNNNN.h5, sweep.h5     sweep      (<stage> = matrix, coated)
//   DIR/<stage>/forest.h5, train.toml, train.json     train      (drilos-train's files)
//   DIR/<stage>/calibration.toml, calibration.json,   calibrate  (drilos-calibrate's files)
//     calibrated_micro.toml
//   DIR/<stage>/resim/run.h5, curve.csv; resim.toml   resimulate (the micro parameters
//   DIR/<stage>/resim_plus_se/, resim_minus_se/          at the mean, mean + se, mean − se)
//   DIR/report.md, report.json, figures/*             report
//   DIR/timings.toml                                  wall time of each stage run in this call
//   DIR/identity/<stage>.toml                         settings and input hashes of each output
//   DIR/.drilos.lock                                  the folder lock
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "drilos/core/drainage_run.hpp"
#include "drilos/core/packing.hpp"
#include "drilos/calib/calibration_io.hpp"
#include "drilos/calib/empirical.hpp"
#include "drilos/calib/inversion.hpp"
#include "drilos/ml/train.hpp"
#include "drilos/pipeline/range_finding.hpp"
#include "drilos/pipeline/sweep.hpp"

namespace drilos {
class ConfigFile;
class ConfigTable;
}

namespace drilos::pipeline {

// [train]: the forest (paper §3.2: 200 trees, depth 50, seed 2, 80/20 split).
struct TrainSettings {
  int n_trees = 200;              // [-]
  int max_depth = 50;             // [-]
  int min_samples_leaf = 1;       // [-]
  std::uint64_t seed = 2;         // forest seed (random_state)
  double test_fraction = 0.2;     // [-] held out for R²
  std::uint64_t split_seed = 2;   // seed of the train/test split
  int permutation_repeats = 5;    // [-] shuffles per input for the permutation importance
  int threads = 0;                // OpenMP threads of the fit (0 = default)
};

// [calibrate]: the inversion (calib::InversionSettings).
struct CalibrateSettings {
  std::string global = "direct_l";       // direct_l | crs2 | mlsl
  std::string local = "nelder_mead";     // sbplx | nelder_mead | bobyqa
  int global_max_evals = 1500;
  int local_max_evals = 400;
  int n_restarts = 4;
  std::uint64_t seed = 2;
};

// [pipeline]: what to chain and against which empirical values.
struct PipelineSettings {
  std::string empirical;                 // CSV (calib empirical layout); "" = data/empirical_table2.csv
  std::string empirical_source = "empirical";  // row source label to use
  std::string matrix_treatment = "matrix";     // row treatment of stage 1
  std::string coated_treatment = "coated";     // row treatment of stage 2
  bool coated_stage = true;              // run stage 2 (needs [packing.coating] enabled)
  bool figures = true;                   // gnuplot figures in the report, when gnuplot is installed
};

// Everything a preset holds, read and validated in one step (strict: unknown keys throw).
struct Preset {
  std::filesystem::path path;
  std::string name;
  core::PackingSettings packing;
  core::SimulationSettings simulation;
  SweepSettings sweep;
  RangeFindingSettings range_finding;  // [sweep.range_finding]
  TrainSettings train;
  CalibrateSettings calibrate;
  PipelineSettings pipeline;
};
Preset load_preset(const std::string& name_or_path);
// core::validate(sim), its errors prefixed with `source` (the file the settings came from:
// the drainage module's own messages, e.g. of pc_steps, name no file).
void validate_settings_of(const core::SimulationSettings& sim, const std::string& source);
// The observables of `sim` on `packing` (read from `file`) before the first step: the section
// raster's memory bound (a named error) and its pixel against the grain size (a warning).
void check_observables(const core::Packing& packing, const core::SimulationSettings& sim, const std::string& file);
// Reads the sections into the settings (used by load_preset and the per-stage mains).
TrainSettings read_train_settings(const ConfigTable& t);
CalibrateSettings read_calibrate_settings(const ConfigTable& t);
PipelineSettings read_pipeline_settings(const ConfigTable& t);
// The settings as TOML, with the preset's keys (stage identities, provenance).
std::string train_settings_toml(const TrainSettings& s);
std::string calibrate_settings_toml(const CalibrateSettings& s);

// ---- train ----------------------------------------------------------------------------
// The train stage is drilos-train's code: `drilos-train SWEEP --outputs a,b,c` with the
// options train_options(s) gives (docs/pipe.md § one code path per stage).
ml::TrainOptions train_options(const TrainSettings& s);
// Trains one forest per output of a, b, c on the successful simulations of sweep.h5 and
// writes forest.h5 + train.json + train.toml into `dir` (ml::write_train_files, the layout
// of docs/formats.md §4.4). Read the report back with ml::read_train_report(train.toml).
ml::TrainReport train_stage(const std::filesystem::path& sweep_file, const TrainSettings& s,
                            const std::filesystem::path& dir);

// ---- calibrate ------------------------------------------------------------------------
// The calibrate stage is drilos-calibrate's code (calib::calibrate, calib::write_calibration_files)
// with the sweep's ranges as bounds and the options inversion_settings(s) gives.
using CalibratedParameter = calib::CalibratedParameter;
using CalibrationOutcome = calib::CalibrationSummary;
using calib::read_calibration;  // calibration.toml, the layout of docs/formats.md §6.3
calib::InversionSettings inversion_settings(const CalibrateSettings& s);
// Inverts `forest_file` against the empirical row (read from `empirical`), within the sweep's
// ranges (read from sweep.h5); writes calibration.toml, calibration.json and
// calibrated_micro.toml (drilos-simulate --micro) into `dir`, and returns what it wrote.
CalibrationOutcome calibrate_stage(const std::filesystem::path& forest_file,
                                   const std::filesystem::path& sweep_file, const std::filesystem::path& empirical,
                                   const calib::MacroParameters& empirical_row, const CalibrateSettings& s,
                                   const std::filesystem::path& dir);
// The empirical file of [pipeline] (data/empirical_table2.csv by default) and a row of it.
std::filesystem::path empirical_file(const PipelineSettings& p);
calib::MacroParameters load_empirical(const PipelineSettings& p, const std::string& treatment);

// ---- resimulate -----------------------------------------------------------------------
// The three runs of the calibration (calibration_io.hpp): the micro parameters found for the
// empirical mean, mean + se and mean − se (the paper's Figs. 8–9 show all three).
inline constexpr const char* kResimRuns[3] = {"mean", "plus_se", "minus_se"};
inline constexpr const char* kResimDirs[3] = {"resim", "resim_plus_se", "resim_minus_se"};
struct ResimulationOutcome {
  double a = 0, b = 0, c = 0, x_star = 0;           // fitted on the re-simulated curve
  double se_a = 0, se_b = 0, se_c = 0, r2 = 0;
  std::array<std::int64_t, 4> cracks{};             // cumulative at the end
  double crack_area = 0;                            // [m²]
  std::vector<double> pc, strain;                   // the curve
  double young_Pa = 0, bond_strength_Pa = 0;        // what was simulated (varied material)
  double seconds = 0;
};
// Runs the drainage of `material` with each of the three calibrated parameter sets (at most
// sweep.jobs at a time, one DEM thread each, as the sweep's draws), with the tortuosity and
// section observables turned on, whatever `sim` says (the report's Fig. 10); writes
// dir/<kResimDirs[k]>/{run.h5,curve.csv} and dir/resim.toml, and returns the runs in the
// order of kResimRuns. Each run resumes from its own checkpoint. A run whose parameters equal
// an earlier one's (the three optima coincide when the targets are out of reach) is not
// simulated again: its folder holds a copy of that run's run.h5 and curve.csv (seconds 0).
std::array<ResimulationOutcome, 3> resimulate_stage(const core::Packing& packing, const core::SimulationSettings& sim,
                                                    const SweepSettings& sweep, const CalibrationOutcome& cal,
                                                    const std::filesystem::path& dir, const std::string& packing_source);
// resim.toml: the mean run at the top level, the others in [plus_se] and [minus_se]; a file
// without those tables (an older layout) gives only the mean (has_se false).
struct ResimulationSet {
  std::array<ResimulationOutcome, 3> runs;  // kResimRuns order
  bool has_se = false;
  const ResimulationOutcome& mean() const { return runs[0]; }
};
ResimulationSet read_resimulation(const std::filesystem::path& resim_toml);

// ---- the whole chain ------------------------------------------------------------------
struct PipelineOptions {
  std::filesystem::path out_dir;
  std::string only;        // "" = all; else one of pack, sweep, train, calibrate, resimulate, report
  int jobs = -1;           // ≥ 0 overrides [sweep] jobs
  bool quiet = false;      // progress on stderr
};
// Runs (or resumes) the pipeline of `preset`. Prints one line per stage to `log`.
void run_pipeline(const Preset& preset, const PipelineOptions& options, std::ostream& log);

// The calibrated parameters of a stage as simulation settings: the values of calibration
// run `run` (0 mean, 1 mean + se, 2 mean − se; kResimRuns).
void apply_calibration(core::SimulationSettings& sim, std::int32_t material, const CalibrationOutcome& cal,
                       std::size_t run = 0);

}  // namespace drilos::pipeline
