// Train, calibrate, resimulate and the chain of stages. The forest is ml's, the inversion
// and the two-segment fit are calib's, the simulation is core's; this file moves data
// between them and files.
#include "drilos/pipeline/stages.hpp"
#include "drilos/pipeline/range_finding.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/folder_lock.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/calib/calibration_io.hpp"
#include "drilos/calib/forest_surrogate.hpp"
#include "drilos/calib/inversion.hpp"
#include "drilos/calib/two_segment.hpp"
#include "drilos/core/observables.hpp"
#include "drilos/core/packing_input.hpp"
#include "drilos/ml/dataset.hpp"
#include "drilos/ml/forest.hpp"
#include "drilos/ml/metrics.hpp"
#include "drilos/pipeline/identity.hpp"
#include "drilos/pipeline/report.hpp"
#include "text_out.hpp"
#include "../warnings.hpp"

namespace drilos::pipeline {

using text::num;
using text::quote;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int get_int(const ConfigTable& t, const std::string& key, int fallback, int lo, int hi = 1 << 30) {
  const std::int64_t v = t.get<std::int64_t>(key, fallback);
  if (v < lo || v > hi) t.fail(key, std::to_string(v), "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

std::uint64_t get_seed(const ConfigTable& t, const std::string& key, std::uint64_t fallback) {
  const std::int64_t v = t.get<std::int64_t>(key, static_cast<std::int64_t>(fallback));
  if (v < 0) t.fail(key, std::to_string(v), "an integer ≥ 0");
  return static_cast<std::uint64_t>(v);
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------

TrainSettings read_train_settings(const ConfigTable& t) {
  TrainSettings s;
  s.n_trees = get_int(t, "n_trees", s.n_trees, 1);
  s.max_depth = get_int(t, "max_depth", s.max_depth, 1);
  s.min_samples_leaf = get_int(t, "min_samples_leaf", s.min_samples_leaf, 1);
  s.seed = get_seed(t, "seed", s.seed);
  s.test_fraction = t.get("test_fraction", s.test_fraction);
  if (!(s.test_fraction > 0.0 && s.test_fraction < 1.0))
    t.fail("test_fraction", num(s.test_fraction), "a fraction in (0, 1)");
  s.split_seed = get_seed(t, "split_seed", s.split_seed);
  s.permutation_repeats = get_int(t, "permutation_repeats", s.permutation_repeats, 1);
  s.threads = get_int(t, "threads", s.threads, 0);
  return s;
}

ml::TrainOptions train_options(const TrainSettings& s) {
  ml::TrainOptions o;  // paper §2.6: random 80 % train, 20 % test; one forest per output
  o.forest.n_trees = s.n_trees;
  o.forest.max_depth = s.max_depth;
  o.forest.min_samples_leaf = s.min_samples_leaf;
  o.forest.seed = s.seed;
  o.forest.mode = ml::MultiOutput::per_output;
  o.forest.n_threads = s.threads;
  o.forest.table_max_bytes = 0;  // as drilos-train: no prediction table (not stored)
  o.test_fraction = s.test_fraction;
  o.split_seed = s.split_seed;
  o.permutation_repeats = s.permutation_repeats;
  o.permutation_seed = s.seed;
  return o;
}

CalibrateSettings read_calibrate_settings(const ConfigTable& t) {
  CalibrateSettings s;
  s.global = t.get<std::string>("global", s.global);
  s.local = t.get<std::string>("local", s.local);
  try {
    (void)calib::global_algorithm_from_string(s.global);
  } catch (const std::exception&) {
    t.fail("global", "'" + s.global + "'", "direct_l, crs2 or mlsl");
  }
  try {
    (void)calib::local_algorithm_from_string(s.local);
  } catch (const std::exception&) {
    t.fail("local", "'" + s.local + "'", "sbplx, nelder_mead or bobyqa");
  }
  s.global_max_evals = get_int(t, "global_max_evals", s.global_max_evals, 1);
  s.local_max_evals = get_int(t, "local_max_evals", s.local_max_evals, 1);
  s.n_restarts = get_int(t, "n_restarts", s.n_restarts, 0);
  s.seed = get_seed(t, "seed", s.seed);
  return s;
}

PipelineSettings read_pipeline_settings(const ConfigTable& t) {
  PipelineSettings s;
  s.empirical = t.get<std::string>("empirical", s.empirical);
  s.empirical_source = t.get<std::string>("empirical_source", s.empirical_source);
  s.matrix_treatment = t.get<std::string>("matrix_treatment", s.matrix_treatment);
  s.coated_treatment = t.get<std::string>("coated_treatment", s.coated_treatment);
  s.coated_stage = t.get<bool>("coated_stage", s.coated_stage);
  s.figures = t.get<bool>("figures", s.figures);
  return s;
}

void validate_settings_of(const core::SimulationSettings& sim, const std::string& source) {
  try {
    core::validate(sim);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(source, 0) == 0) throw;  // names the file already
    throw Error(source + ": " + what);
  }
}

void check_observables(const core::Packing& packing, const core::SimulationSettings& sim, const std::string& file) {
  if (!sim.section || packing.radius.empty()) return;
  const double r_min = *std::min_element(packing.radius.begin(), packing.radius.end());
  const std::string w = core::check_section_resolution(packing.box_lo, packing.box_hi, r_min, sim.section_pixel_m, file);
  if (!w.empty()) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

Preset load_preset(const std::string& name_or_path) {
  Preset p;
  p.path = core::resolve_preset(name_or_path);
  p.name = name_or_path;
  auto doc = ConfigFile::load(p.path);
  p.packing = core::read_packing_settings(doc.table("packing"));
  p.packing.preset = name_or_path;
  core::read_simulation_settings(doc, p.simulation);
  p.sweep = read_sweep_settings(doc.table("sweep"));
  p.range_finding = read_range_finding_settings(doc.table("sweep").sub("range_finding"));
  p.train = read_train_settings(doc.table("train"));
  p.calibrate = read_calibrate_settings(doc.table("calibrate"));
  p.pipeline = read_pipeline_settings(doc.table("pipeline"));
  doc.finish();
  validate_settings_of(p.simulation, p.path.string());
  // A relative empirical path is relative to the preset's folder
  if (!p.pipeline.empirical.empty() && std::filesystem::path(p.pipeline.empirical).is_relative())
    p.pipeline.empirical = (p.path.parent_path() / p.pipeline.empirical).string();
  return p;
}

// ---------------------------------------------------------------------------------------
// train
// ---------------------------------------------------------------------------------------

ml::TrainReport train_stage(const std::filesystem::path& sweep_file, const TrainSettings& s,
                            const std::filesystem::path& dir) {
  if (const std::int64_t n_ok = read_sweep_n_ok(sweep_file); n_ok < 5)
    fail(sweep_file.string(), "attribute n_ok", std::to_string(n_ok) + " successful simulations",
         "at least 5 to train and test a forest (see draws/reason for the failures)");
  // drilos-train's path: `drilos-train SWEEP --outputs a,b,c` with train_options(s)
  const ml::Dataset data = ml::read_dataset(sweep_file, {}, {"a", "b", "c"});
  for (const auto& w : warn::constant_outputs(data)) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const auto result = ml::train(data, nullptr, train_options(s));
  std::filesystem::create_directories(dir);
  ml::write_train_files(result, {.forest = dir / "forest.h5", .json = dir / "train.json", .toml = dir / "train.toml"});
  return result.report;
}

// ---------------------------------------------------------------------------------------
// calibrate
// ---------------------------------------------------------------------------------------

std::filesystem::path empirical_file(const PipelineSettings& p) {
  return p.empirical.empty() ? core::data_dir() / "empirical_table2.csv" : std::filesystem::path(p.empirical);
}

calib::MacroParameters load_empirical(const PipelineSettings& p, const std::string& treatment) {
  const std::filesystem::path file = empirical_file(p);
  const auto rows = calib::read_empirical_csv(file);
  return calib::find_row(rows, p.empirical_source, treatment, file.string());
}

calib::InversionSettings inversion_settings(const CalibrateSettings& s) {
  calib::InversionSettings is;
  is.global = calib::global_algorithm_from_string(s.global);
  is.local = calib::local_algorithm_from_string(s.local);
  is.global_max_evals = s.global_max_evals;
  is.local_max_evals = s.local_max_evals;
  is.n_restarts = s.n_restarts;
  is.seed = s.seed;
  return is;
}

CalibrationOutcome calibrate_stage(const std::filesystem::path& forest_file, const std::filesystem::path& sweep_file,
                                   const std::filesystem::path& empirical, const calib::MacroParameters& emp,
                                   const CalibrateSettings& s, const std::filesystem::path& dir) {
  // drilos-calibrate's path: --bound NAME=LOWER:UPPER[:log] per sweep range, --micro-map
  // NAME=<material>.<key> per parameter, with the options of inversion_settings(s)
  std::vector<calib::ParameterBound> bounds;
  std::vector<std::pair<std::string, std::string>> micro_map;
  for (const auto& r : read_sweep_ranges(sweep_file)) {
    bounds.push_back({r.name, r.lower, r.upper, r.log_scale});
    const auto id = MicroParameter::parse(r.name, sweep_file.string());
    micro_map.push_back({r.name, std::string(material_name(id.material)) + "." + id.key()});
  }
  const auto forest = std::make_shared<const ml::Forest>(ml::Forest::load(forest_file));
  for (const auto& w : warn::bounds_outside_training(*forest, bounds))
    std::fprintf(stderr, "warning: %s: %s\n", forest_file.c_str(), w.c_str());
  const auto problem = calib::make_problem(calib::forest_surrogate(forest, forest_file.string()), bounds, {}, {});
  const calib::InversionSettings is = inversion_settings(s);
  const auto result = calib::calibrate(problem, emp, is);
  const calib::CalibrationRecord rec{forest_file.string(), empirical.string(), emp, is, &problem, &result, nullptr};
  std::filesystem::create_directories(dir);
  calib::write_calibration_files(rec, {.toml = dir / "calibration.toml", .json = dir / "calibration.json",
                                       .micro = dir / "calibrated_micro.toml", .micro_map = micro_map});
  return read_calibration(dir / "calibration.toml");
}

void apply_calibration(core::SimulationSettings& sim, std::int32_t material, const CalibrationOutcome& cal,
                       std::size_t run) {
  for (const auto& p : cal.parameters) {
    const auto id = MicroParameter::parse(p.name, "calibration of " + std::string(material_name(material)));
    if (id.material != material)
      fail("calibration of " + std::string(material_name(material)), "parameter '" + p.name + "'",
           "a parameter of " + std::string(material_name(id.material)), "the calibrated material's parameters");
    id.in(sim) = p.values.at(run);
  }
}

// ---------------------------------------------------------------------------------------
// resimulate
// ---------------------------------------------------------------------------------------

namespace {

// One re-simulation (run k of kResimRuns) into dir/kResimDirs[k]
ResimulationOutcome resimulate_one(const core::Packing& packing, const core::SimulationSettings& sim,
                                   const SweepSettings& sweep, const CalibrationOutcome& cal, std::size_t k,
                                   const std::filesystem::path& dir, const std::string& packing_source) {
  const auto t0 = std::chrono::steady_clock::now();
  core::SimulationSettings s = sim;
  apply_calibration(s, sweep.material, cal, k);
  s.dem.n_threads = 1;  // one DEM thread, as each sweep simulation (the results do not depend on it)
  core::RunOptions opt;
  opt.out_dir = dir / kResimDirs[k];
  opt.packing_source = packing_source;
  opt.resume = std::filesystem::exists(opt.out_dir / "checkpoint.h5");
  std::filesystem::create_directories(opt.out_dir);
  const auto run = core::run_drainage(packing, s, opt);
  if (!run.completed)
    fail(packing_source, std::string("re-simulation at ") + kResimRuns[k], "an incomplete run", "all pressure steps");
  ResimulationOutcome r;
  r.young_Pa = s.materials[sweep.material].young_Pa;
  r.bond_strength_Pa = s.materials[sweep.material].bond_strength_Pa;
  for (const auto& st : run.steps) r.pc.push_back(st.pc), r.strain.push_back(st.strain);
  r.cracks = run.steps.back().cracks_cum;
  r.crack_area = run.steps.back().crack_area_cum;
  calib::TwoSegmentSettings fs;
  fs.min_points_per_segment = sweep.min_points_per_segment;
  fs.x_star_min = sweep.x_star_min_Pa;
  fs.x_star_max = sweep.x_star_max_Pa;
  fs.source = (opt.out_dir / "curve.csv").string();
  const auto fit = calib::fit_two_segment(r.pc, r.strain, fs);
  r.a = fit.a, r.b = fit.b, r.c = fit.c, r.x_star = fit.x_star;
  r.se_a = fit.se_a, r.se_b = fit.se_b, r.se_c = fit.se_c, r.r2 = fit.r2;
  r.seconds = seconds_since(t0);
  return r;
}

// The keys of one run in resim.toml
void write_resim_keys(std::ostream& t, const ResimulationOutcome& r) {
  t << "young = " << num(r.young_Pa) << "\nbond_strength = " << num(r.bond_strength_Pa) << "\na = " << num(r.a)
    << "\nb = " << num(r.b) << "\nc = " << num(r.c) << "\nx_star = " << num(r.x_star) << "\nse_a = " << num(r.se_a)
    << "\nse_b = " << num(r.se_b) << "\nse_c = " << num(r.se_c) << "\nr2 = " << num(r.r2)
    << "\ncracks = " << text::list({double(r.cracks[0]), double(r.cracks[1]), double(r.cracks[2]), double(r.cracks[3])})
    << "\ncrack_area = " << num(r.crack_area) << "\nseconds = " << num(r.seconds) << "\npc = " << text::list(r.pc)
    << "\nstrain = " << text::list(r.strain) << "\n";
}

ResimulationOutcome read_resim_keys(const ConfigTable& t) {
  ResimulationOutcome r;
  r.young_Pa = t.require<double>("young");
  r.bond_strength_Pa = t.require<double>("bond_strength");
  r.a = t.require<double>("a"), r.b = t.require<double>("b"), r.c = t.require<double>("c");
  r.x_star = t.require<double>("x_star");
  r.se_a = t.require<double>("se_a"), r.se_b = t.require<double>("se_b"), r.se_c = t.require<double>("se_c");
  r.r2 = t.require<double>("r2");
  const auto cr = t.require<std::vector<double>>("cracks");
  for (std::size_t k = 0; k < 4 && k < cr.size(); ++k) r.cracks[k] = static_cast<std::int64_t>(cr[k]);
  r.crack_area = t.require<double>("crack_area");
  r.seconds = t.require<double>("seconds");
  r.pc = t.require<std::vector<double>>("pc");
  r.strain = t.require<std::vector<double>>("strain");
  return r;
}

}  // namespace

std::array<ResimulationOutcome, 3> resimulate_stage(const core::Packing& packing, const core::SimulationSettings& sim,
                                                    const SweepSettings& sweep, const CalibrationOutcome& cal,
                                                    const std::filesystem::path& dir, const std::string& packing_source) {
  core::SimulationSettings s = sim;
  s.tortuosity = true;  // Fig. 10 of the report: tortuosity and inter-aggregate section area
  s.section = true;
  try {
    check_observables(packing, s, packing_source);
  } catch (const Error& e) {
    if (sim.section) throw;  // asked for by the preset: its error stands
    // Turned on here only for the report: a section raster that does not fit is left off
    std::fprintf(stderr, "warning: %s: the re-simulation's section observable (Fig. 10) is left off: %s\n",
                 packing_source.c_str(), e.what());
    s.section = false;
  }
  // Runs whose parameters equal an earlier run's (bit for bit: the three optima coincide when
  // the targets lie outside the forest's reach) are not simulated again: their folder gets
  // a copy of that run's files
  std::array<std::size_t, 3> same_as = {0, 1, 2};
  for (std::size_t k = 1; k < 3; ++k)
    for (std::size_t j = 0; j < k; ++j)
      if (same_as[k] == k) {
        bool equal = true;
        for (const auto& p : cal.parameters) equal = equal && p.values.at(k) == p.values.at(j);
        if (equal) same_as[k] = j;
      }
  std::vector<std::size_t> distinct;
  for (std::size_t k = 0; k < 3; ++k)
    if (same_as[k] == k) distinct.push_back(k);
  std::array<ResimulationOutcome, 3> runs;
  const auto errors = run_on_fresh_threads(sweep.jobs, distinct.size(), [&](std::size_t q) {
    runs[distinct[q]] = resimulate_one(packing, s, sweep, cal, distinct[q], dir, packing_source);
  });
  if (!errors.empty()) throw Error(errors.front());
  for (std::size_t k = 0; k < 3; ++k) {
    if (same_as[k] == k) continue;
    runs[k] = runs[same_as[k]];
    runs[k].seconds = 0.0;
    const auto from = dir / kResimDirs[same_as[k]], to = dir / kResimDirs[k];
    std::filesystem::remove_all(to);
    std::filesystem::create_directories(to);
    for (const char* f : {"run.h5", "curve.csv"})
      std::filesystem::copy_file(from / f, to / f, std::filesystem::copy_options::overwrite_existing);
  }
  std::ostringstream t;
  t << "# drilos re-simulations with the calibrated micro parameters of " << material_name(sweep.material)
    << ": at the empirical mean (top level), mean + se [plus_se] and mean − se [minus_se]\n";
  write_resim_keys(t, runs[0]);
  for (std::size_t k = 1; k < runs.size(); ++k) {
    t << "\n[" << kResimRuns[k] << "]\n";
    write_resim_keys(t, runs[k]);
  }
  write_text_atomic(dir / "resim.toml", t.str());
  return runs;
}

ResimulationSet read_resimulation(const std::filesystem::path& path) {
  auto doc = ConfigFile::load(path);
  auto t = doc.root();
  ResimulationSet set;
  set.runs[0] = read_resim_keys(t);
  set.has_se = t.has("plus_se") && t.has("minus_se");
  if (set.has_se)
    for (std::size_t k = 1; k < set.runs.size(); ++k) set.runs[k] = read_resim_keys(t.sub(kResimRuns[k]));
  doc.finish();
  return set;
}

// ---------------------------------------------------------------------------------------
// Settings as TOML (the stage identities; the same keys as the preset)
// ---------------------------------------------------------------------------------------

std::string train_settings_toml(const TrainSettings& s) {
  std::ostringstream o;
  o << "[train]\nn_trees = " << s.n_trees << "\nmax_depth = " << s.max_depth
    << "\nmin_samples_leaf = " << s.min_samples_leaf << "\nseed = " << s.seed << "\ntest_fraction = " << num(s.test_fraction)
    << "\nsplit_seed = " << s.split_seed << "\npermutation_repeats = " << s.permutation_repeats << "\n";
  return o.str();  // threads: results do not depend on it
}

std::string calibrate_settings_toml(const CalibrateSettings& s) {
  std::ostringstream o;
  o << "[calibrate]\nglobal = " << quote(s.global) << "\nlocal = " << quote(s.local)
    << "\nglobal_max_evals = " << s.global_max_evals << "\nlocal_max_evals = " << s.local_max_evals
    << "\nn_restarts = " << s.n_restarts << "\nseed = " << s.seed << "\n";
  return o.str();
}

// ---------------------------------------------------------------------------------------
// The chain
// ---------------------------------------------------------------------------------------

namespace {

// The layout of train.toml/.json and calibration.toml/.json: 2 = drilos-train's and
// drilos-calibrate's (1, not recorded: the pipeline's own layouts before them)
const char* const kOutputLayout = "2";

// The empirical row a stage inverts, as identity entries (the file may hold other rows)
void add_empirical(Identity& id, const calib::MacroParameters& e) {
  id.add("empirical.row", quote(e.source + "/" + e.treatment));
  id.add("empirical.abc", text::list({e.a, e.b, e.c}));
  id.add("empirical.se", text::list({e.se_a, e.se_b, e.se_c}));
}

Identity sweep_stage_identity(const core::SimulationSettings& sim, const SweepSettings& sw,
                              const std::string& packing_hash) {
  Identity id;
  core::SimulationSettings sk = sim;
  sk.dem.n_threads = 1;  // as run_sweep: one DEM thread per simulation
  SweepSettings key = sw;
  key.jobs = 0;          // results do not depend on the number of jobs
  id.add_toml(core::settings_toml(sk));
  id.add_toml(sweep_settings_toml(key));
  id.add("input.packing", packing_hash);
  return id;
}

}  // namespace

void run_pipeline(const Preset& preset, const PipelineOptions& o, std::ostream& log) {
  static const std::vector<std::string> kStages = {"pack", "ranges", "sweep", "train", "calibrate", "resimulate", "report"};
  if (!o.only.empty() && std::find(kStages.begin(), kStages.end(), o.only) == kStages.end())
    fail("command line", "--only", "'" + o.only + "'", "pack, ranges, sweep, train, calibrate, resimulate or report");
  if (o.jobs < -1) fail("command line", "--jobs", std::to_string(o.jobs), "0 (all cores) or a number of simulations ≥ 1");
  const auto& dir = o.out_dir;
  const bool want_coated = preset.pipeline.coated_stage;
  if (want_coated && !preset.packing.coating.enabled)
    fail(preset.path.string(), "pipeline.coated_stage", "true with packing.coating.enabled = false",
         "coating enabled, or coated_stage = false");

  // Everything that can be checked before the first simulation is checked here: the sweep
  // settings as run, the empirical rows of both stages, the training set size
  SweepSettings sweep_base = preset.sweep;
  if (o.jobs >= 0) sweep_base.jobs = o.jobs;
  validate(sweep_base, preset.path.string() + ": [sweep]");
  if (sweep_base.n_simulations < 5)
    fail(preset.path.string(), "key 'sweep.n_simulations'", std::to_string(sweep_base.n_simulations),
         "at least 5 (the train stage fits and tests a forest on the successful simulations)");
  const auto emp_matrix = load_empirical(preset.pipeline, preset.pipeline.matrix_treatment);
  std::optional<calib::MacroParameters> emp_coated;
  if (want_coated) emp_coated = load_empirical(preset.pipeline, preset.pipeline.coated_treatment);

  const FolderLock lock(dir);  // one process per output folder
  std::ostringstream timings;
  timings << "# wall time [s] of the stages run by the last `drilos run` (skipped: already complete)\n";
  const auto id_dir = dir / "identity";

  // A stage runs when asked for alone, when its output is missing, or when the settings and
  // inputs it was made from (its identity) differ from the current ones
  auto wanted = [&](const std::string& stage, const std::string& label, const std::filesystem::path& output,
                    const Identity& id) {
    if (!o.only.empty()) return o.only == stage;
    if (!std::filesystem::exists(output)) return true;
    std::string shown = label;  // matrix_train → matrix train, as the other log lines
    std::replace(shown.begin(), shown.end(), '_', ' ');
    const auto recorded = Identity::load(id_dir / (label + ".toml"));
    if (!recorded) {
      log << "  " << shown << ": " << output.string() << " has no recorded identity (an older drilos, or an interrupted stage): redone\n";
      return true;
    }
    const std::string diff = id.differences(*recorded);
    if (diff.empty()) return false;
    log << "  " << shown << ": changed since " << output.string() << " was made (" << diff << "): redone\n";
    return true;
  };
  auto done = [&](const std::string& label, const Identity& id) { id.save(id_dir / (label + ".toml")); };
  auto need = [&](const std::filesystem::path& input, const std::string& stage) {
    if (!std::filesystem::exists(input))
      fail(input.string(), "input of stage " + stage, "missing file", "the output of the earlier stage (run `drilos run` without --only)");
  };
  auto timed = [&](const std::string& label, auto&& fn) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const double dt = seconds_since(t0);
    log << "  " << label << ": " << text::sig(dt, 4) << " s\n" << std::flush;
    std::string key = label;
    for (char& c : key) if (c == ' ') c = '_';
    timings << key << " = " << num(dt) << "\n";
  };
  auto skipped = [&](const std::string& label) { log << "  " << label << ": done already, skipped\n" << std::flush; };

  // With --only, the other stages are left alone: neither run nor asked for their inputs
  auto other = [&](const std::string& stage) { return !o.only.empty() && o.only != stage; };

  // pack: the matrix and the coated packing
  const auto packing_file = dir / "packing.h5", coated_file = dir / "packing_coated.h5";
  Identity pack_id;
  pack_id.add_toml(core::packing_settings_toml(preset.packing));
  pack_id.add("pipeline.coated_stage", want_coated ? "true" : "false");
  // A changed packing makes every sweep of the old one stale, and a sweep is refused, never
  // overwritten: refuse before the new packing replaces the old one
  if (const auto recorded = Identity::load(id_dir / "pack.toml"); o.only.empty() && recorded) {
    const std::string diff = pack_id.differences(*recorded);
    for (const char* name : {"matrix", "coated"})
      if (!diff.empty() && std::filesystem::exists(dir / name / "sweep" / "runs"))
        fail((dir / name / "sweep").string(), "",
             "simulations of the packing made before its settings changed (" + diff + ")",
             "the settings they were made with: restore them, remove " + (dir / name / "sweep").string() +
                 " (and the later stages' files), or use another --out");
  }
  const bool pack_now = wanted("pack", "pack", want_coated ? coated_file : packing_file, pack_id) ||
                        (o.only.empty() && !std::filesystem::exists(packing_file));
  if (other("pack")) {
    // not asked for
  } else if (pack_now) {
    timed("pack", [&] {
      const auto matrix = core::generate_matrix(preset.packing);
      const std::string toml = core::packing_settings_toml(preset.packing);
      core::write_packing_h5(packing_file, matrix, toml);
      if (want_coated) core::write_packing_h5(coated_file, core::generate_coated(preset.packing, matrix), toml);
      done("pack", pack_id);
    });
  } else skipped("pack");

  // The two calibration stages
  struct Stage {
    std::string name, treatment;
    std::int32_t material;
    std::filesystem::path packing;
    calib::MacroParameters empirical;
  };
  std::vector<Stage> stages = {{"matrix", preset.pipeline.matrix_treatment, core::kMatrix, packing_file, emp_matrix}};
  if (want_coated) stages.push_back({"coated", preset.pipeline.coated_treatment, core::kCoating, coated_file, *emp_coated});
  core::SimulationSettings sim = preset.simulation;
  for (const auto& st : stages) {
    const auto sdir = dir / st.name;
    SweepSettings sw = sweep_base;
    sw.material = st.material;
    const auto sweep_file = sdir / "sweep" / "sweep.h5";
    std::vector<SimulationRecord> reused;  // range-finding probes taken as sweep draws
    // ranges: probe the corners and centre of the ranges and widen them towards the targets
    if (preset.range_finding.enabled && !(other("ranges") && other("sweep"))) {
      const auto rdir = sdir / "ranges";
      if (!other("ranges")) {
        need(st.packing, "ranges");
        Identity ranges_id = sweep_stage_identity(sim, sw, core::file_hash(st.packing));
        ranges_id.add_toml(range_finding_toml(preset.range_finding));
        add_empirical(ranges_id, st.empirical);
        if (wanted("ranges", st.name + "_ranges", rdir / "ranges.toml", ranges_id)) {
          timed(st.name + " ranges", [&] {
            const auto packing = core::load_packing(st.packing);
            find_ranges(packing, sim, sw, preset.range_finding, st.empirical, rdir, core::file_hash(st.packing), log);
            done(st.name + "_ranges", ranges_id);
          });
        } else skipped(st.name + " ranges");
      }
      need(rdir / "ranges.toml", "sweep");
      const MaterialRanges found = read_found_ranges(rdir / "ranges.toml");
      (st.material == core::kCoating ? sw.coating : sw.matrix) = found;
      // The probes inside the found ranges are draws of the sweep: that many fewer are sampled
      if (preset.range_finding.reuse_probes) {
        reused = probes_inside(read_probes(rdir, sim, st.material, core::file_hash(st.packing)), found);
        const auto n_reused = std::min<std::int64_t>(static_cast<std::int64_t>(reused.size()), sw.n_simulations - 1);
        reused.resize(static_cast<std::size_t>(std::max<std::int64_t>(n_reused, 0)));
        for (auto& r : reused) r.probe = r.index;
        sw.n_simulations -= static_cast<std::int64_t>(reused.size());
      }
    }
    // sweep: its simulations are the expensive part, so a sweep folder of other settings is
    // refused (naming what changed), never overwritten
    if (!other("sweep")) {
      need(st.packing, "sweep");
      const std::string packing_hash = core::file_hash(st.packing);
      Identity sweep_id = sweep_stage_identity(sim, sw, packing_hash);
      for (const auto& r : reused) {
        sweep_id.add("input.probe_" + std::to_string(r.probe), core::file_hash(probe_path(sdir / "ranges", r.probe)));
      }
      const std::string sweep_label = st.name + "_sweep";
      if (std::filesystem::exists(sdir / "sweep" / "runs")) {
        const auto recorded = Identity::load(id_dir / (sweep_label + ".toml"));
        const std::string diff = recorded ? sweep_id.differences(*recorded) : "";
        if (!diff.empty())
          fail((sdir / "sweep").string(), "", "simulations of other settings or another packing (" + diff + ")",
               "the settings they were made with: restore them, remove " + (sdir / "sweep").string() +
                   " (and the later stages' files), or use another --out");
      }
      if (wanted("sweep", sweep_label, sweep_file, sweep_id)) {
        timed(st.name + " sweep", [&] {
          const auto packing = core::load_packing(st.packing);
          check_observables(packing, sim, st.packing.string());
          if (!std::filesystem::exists(sdir / "sweep" / "runs")) done(sweep_label, sweep_id);  // before the first run file
          SweepOptions so{.sweep_dir = sdir / "sweep", .packing_hash = packing_hash,
                          .packing_source = st.packing.string(), .quiet = o.quiet};
          so.reused = reused;
          const auto r = run_sweep(packing, sim, sw, so);
          done(sweep_label, sweep_id);
          log << "  " << st.name << " sweep: " << r.n_ok << " ok, " << r.n_failed << " failed, " << r.n_run_now
              << " simulated now (" << sw.n_simulations << " draws, " << to_string(sw.sampling) << ", "
              << reused.size() << " range-finding probes reused)\n";
        });
      } else skipped(st.name + " sweep");
    }
    // train
    if (!other("train")) {
      need(sweep_file, "train");
      Identity train_id;
      train_id.add_toml(train_settings_toml(preset.train));
      train_id.add("output.layout", kOutputLayout);  // an older folder's train.toml: redone in this layout
      train_id.add("input.sweep", core::file_hash(sweep_file));
      if (wanted("train", st.name + "_train", sdir / "train.toml", train_id)) {
        timed(st.name + " train", [&] {
          const auto r = train_stage(sweep_file, preset.train, sdir);
          done(st.name + "_train", train_id);
          const Eigen::VectorXd& r2 = *r.test_r2;  // test_fraction > 0: there is a test part
          log << "  " << st.name << " train: R² test a " << text::sig(r2(0)) << ", b " << text::sig(r2(1))
              << ", c " << text::sig(r2(2)) << " (" << r.n_train << " train / " << r.n_test << " test)\n";
        });
      } else skipped(st.name + " train");
    }
    // calibrate
    if (!other("calibrate")) {
      need(sdir / "forest.h5", "calibrate");
      Identity cal_id;
      cal_id.add_toml(calibrate_settings_toml(preset.calibrate));
      cal_id.add("output.layout", kOutputLayout);
      add_empirical(cal_id, st.empirical);
      cal_id.add("input.forest", core::file_hash(sdir / "forest.h5"));
      cal_id.add("input.sweep", core::file_hash(sweep_file));
      if (wanted("calibrate", st.name + "_calibrate", sdir / "calibration.toml", cal_id)) {
        timed(st.name + " calibrate", [&] {
          const auto c = calibrate_stage(sdir / "forest.h5", sweep_file, empirical_file(preset.pipeline), st.empirical,
                                         preset.calibrate, sdir);
          done(st.name + "_calibrate", cal_id);
          log << "  " << st.name << " calibrate: E = " << text::sig(c.parameters[0].values[0], 4) << " Pa (cv "
              << text::sig(100 * c.parameters[0].cv) << " %), σt = " << text::sig(c.parameters[1].values[0], 4)
              << " Pa (cv " << text::sig(100 * c.parameters[1].cv) << " %), OF " << text::sig(100 * c.objective[0]) << " %\n";
        });
      } else skipped(st.name + " calibrate");
    }
    // resimulate
    if (!other("resimulate")) {
      need(sdir / "calibration.toml", "resimulate");
      need(st.packing, "resimulate");
      const auto cal = read_calibration(sdir / "calibration.toml");
      Identity resim_id = sweep_stage_identity(sim, sw, core::file_hash(st.packing));
      resim_id.add("input.calibration", core::file_hash(sdir / "calibration.toml"));
      resim_id.add("resimulate.runs", "mean, plus_se, minus_se; tortuosity and section on");
      const std::string resim_label = st.name + "_resimulate";
      if (wanted("resimulate", resim_label, sdir / "resim.toml", resim_id)) {
        timed(st.name + " resimulate", [&] {
          // A checkpoint of a re-simulation with other settings cannot be resumed: start over
          const auto recorded = Identity::load(id_dir / (resim_label + ".toml"));
          if (recorded && !resim_id.differences(*recorded).empty()) {
            for (const char* d : kResimDirs) {
              std::error_code ec;
              std::filesystem::remove(sdir / d / "checkpoint.h5", ec);
            }
          }
          done(resim_label, resim_id);  // the identity of the checkpoint about to be written
          const auto packing = core::load_packing(st.packing);
          const auto runs = resimulate_stage(packing, sim, sw, cal, sdir, st.packing.string());
          for (std::size_t k = 0; k < runs.size(); ++k)
            log << "  " << st.name << " resimulate (" << kResimRuns[k] << "): a " << text::sig(runs[k].a) << " 1/Pa, b "
                << text::sig(runs[k].b) << " 1/Pa, c " << text::sig(runs[k].c) << "\n";
        });
      } else skipped(st.name + " resimulate");
    }
    // Stage 2 keeps the matrix at its calibrated values (needed by any coated stage that runs)
    if (st.material == core::kMatrix && want_coated && !(o.only == "pack" || o.only == "report")) {
      need(sdir / "calibration.toml", "coated " + (o.only.empty() ? std::string("sweep") : o.only));
      apply_calibration(sim, core::kMatrix, read_calibration(sdir / "calibration.toml"));
    }
  }

  // report
  Identity report_id;
  report_id.add("pipeline.figures", preset.pipeline.figures ? "true" : "false");
  report_id.add("pipeline.empirical", quote(preset.pipeline.empirical));
  report_id.add("pipeline.empirical_source", quote(preset.pipeline.empirical_source));
  for (const auto& st : stages)
    for (const char* f : {"train.toml", "calibration.toml", "resim.toml"})
      if (std::filesystem::exists(dir / st.name / f))
        report_id.add("input." + st.name + "." + f, core::file_hash(dir / st.name / f));
  if (!other("report")) {
    if (wanted("report", "report", dir / "report.md", report_id)) {
      timed("report", [&] {
        ReportOptions ro;
        ro.figures = preset.pipeline.figures;
        ro.empirical = preset.pipeline.empirical;
        ro.empirical_source = preset.pipeline.empirical_source;
        write_report(dir, ro, log);
        done("report", report_id);
      });
    } else skipped("report");
  }
  write_text_atomic(dir / "timings.toml", timings.str());
}

}  // namespace drilos::pipeline
