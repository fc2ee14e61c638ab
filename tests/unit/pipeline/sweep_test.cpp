// Sweep stage: reproducible draws inside their ranges (linear and log), settings errors,
// resume after an interruption, independence of the number of jobs, failures recorded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/dem.hpp"
#include "drilos/core/packing_input.hpp"
#include "drilos/pipeline/stages.hpp"
#include "drilos/pipeline/sweep.hpp"

namespace pl = drilos::pipeline;
namespace core = drilos::core;

namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Two sweeps agree: same draws and outcomes exactly, curves and fits to 1e-9 relative.
// (Not bit for bit: core::run_drainage differs at ~1e-13 relative depending on what ran
// before it in the process — reported to core; sequential runs in fresh processes agree.)
void expect_same_records(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto ra = pl::read_sweep_records(a), rb = pl::read_sweep_records(b);
  ASSERT_EQ(ra.size(), rb.size());
  auto near = [](double x, double y) { return x == y || (std::isnan(x) && std::isnan(y)) || std::abs(x - y) <= 1e-9 * std::max(std::abs(x), std::abs(y)); };
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].index, rb[i].index);
    EXPECT_EQ(ra[i].params, rb[i].params);
    EXPECT_EQ(ra[i].status, rb[i].status);
    EXPECT_EQ(ra[i].cracks, rb[i].cracks);
    ASSERT_EQ(ra[i].strain.size(), rb[i].strain.size());
    for (std::size_t k = 0; k < ra[i].strain.size(); ++k) EXPECT_TRUE(near(ra[i].strain[k], rb[i].strain[k])) << i << " " << k;
    ASSERT_EQ(ra[i].saturation.size(), rb[i].saturation.size());
    for (std::size_t k = 0; k < ra[i].saturation.size(); ++k)
      EXPECT_TRUE(near(ra[i].saturation[k], rb[i].saturation[k])) << i << " " << k << ": " << ra[i].saturation[k] << " vs " << rb[i].saturation[k];
    EXPECT_EQ(ra[i].reason, rb[i].reason);
    EXPECT_TRUE(near(ra[i].a, rb[i].a) && near(ra[i].b, rb[i].b) && near(ra[i].c, rb[i].c)) << i;
  }
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("drilos_pipeline_test_" + name);
  std::filesystem::remove_all(d);
  return d;
}

// A small coupled drainage: 96 FCC spheres, 8 pressure steps, short equilibrations.
core::SimulationSettings small_simulation(bool rigid = false) {
  core::SimulationSettings s;
  s.rigid = rigid;
  s.drainage.pc_steps = {1500, 3000, 4500, 6000, 7500, 9000, 10500, 12000};
  s.equilibrium_max_steps = 400;
  s.equilibrium_check_interval = 100;
  s.permeability = false;
  s.tortuosity = false;
  s.section = false;
  s.laser_points = 64;
  return s;
}

pl::SweepSettings small_sweep(std::int64_t n) {
  pl::SweepSettings s;
  s.n_simulations = n;
  s.seed = 11;
  s.min_points_per_segment = 3;
  return s;
}

pl::SweepOptions opts(const std::filesystem::path& dir, const std::string& hash, std::int64_t stop_after = -1) {
  pl::SweepOptions o;
  o.sweep_dir = dir;
  o.packing_hash = hash;
  o.stop_after = stop_after;
  return o;
}

const core::Packing& packing() {
  static const core::Packing p = core::load_packing(std::string(DRILOS_SOURCE_DIR) + "/tests/e2e/data/fcc_small.txt");
  return p;
}

}  // namespace

TEST(SweepDraws, LatinHypercubeHitsEveryStratumOfEachParameterOnce) {
  for (const std::int64_t n : {1, 7, 100}) {
    const auto u = pl::draw_unit(n, 2, 5, pl::Sampling::latin_hypercube);
    for (int d = 0; d < 2; ++d) {
      std::vector<int> hits(static_cast<std::size_t>(n), 0);
      for (const auto& row : u) {
        ASSERT_GE(row[d], 0.0);
        ASSERT_LT(row[d], 1.0);
        ++hits[static_cast<std::size_t>(std::floor(row[d] * static_cast<double>(n)))];
      }
      for (int h : hits) EXPECT_EQ(h, 1) << "n = " << n << ", dimension " << d;
    }
  }
}

TEST(SweepDraws, SameSeedGivesSameDrawsAndAnotherSeedOthers) {
  pl::SweepSettings s = small_sweep(50);
  const auto a = pl::draw_parameters(s), b = pl::draw_parameters(s);
  EXPECT_EQ(a, b);
  s.seed = 12;
  EXPECT_NE(a, pl::draw_parameters(s));
  s.sampling = pl::Sampling::uniform;
  const auto c = pl::draw_parameters(s);
  // Uniform draws are per-point streams: a longer sweep extends a shorter one
  s.n_simulations = 80;
  const auto d = pl::draw_parameters(s);
  EXPECT_TRUE(std::equal(c.begin(), c.end(), d.begin()));
}

TEST(SweepDraws, MatrixDrawsStayInsidePaperRanges) {
  pl::SweepSettings s = small_sweep(250);
  for (const auto sampling : {pl::Sampling::latin_hypercube, pl::Sampling::uniform}) {
    s.sampling = sampling;
    for (const auto& p : pl::draw_parameters(s)) {
      EXPECT_GE(p[0], 6e6);
      EXPECT_LE(p[0], 9e6);
      EXPECT_GE(p[1], 400.0);
      EXPECT_LE(p[1], 1000.0);
    }
  }
}

TEST(SweepDraws, CoatingBondStrengthIsUniformInLogSpaceOverItsDecades) {
  pl::SweepSettings s = small_sweep(90);
  s.material = core::kCoating;
  const auto draws = pl::draw_parameters(s);
  // Each of the 90 strata of ln σt over [ln 2e5, ln 1e14] holds one draw; on a linear scale
  // almost all draws would instead lie above 1e12 Pa
  std::vector<int> hits(90, 0);
  int below_1e9 = 0;
  for (const auto& p : draws) {
    EXPECT_GE(p[1], 2e5);
    EXPECT_LE(p[1], 1e14);
    EXPECT_GE(p[0], 6e6);
    EXPECT_LE(p[0], 22e6);
    const double u = (std::log(p[1]) - std::log(2e5)) / (std::log(1e14) - std::log(2e5));
    ++hits[static_cast<std::size_t>(std::floor(u * 90))];
    if (p[1] < 1e9) ++below_1e9;
  }
  for (int h : hits) EXPECT_EQ(h, 1);
  // ln(1e9/2e5)/ln(1e14/2e5) = 0.4235 → 38.1 of 90 strata, ±1 for the stratum holding 1e9
  EXPECT_NEAR(below_1e9, 38, 1);
}

TEST(ParameterRange, LinearMidpointIsMeanLogMidpointIsGeometricMean) {
  const pl::ParameterRange lin{"x", "Pa", 400.0, 1000.0, false};
  const pl::ParameterRange lg{"y", "Pa", 2e5, 1e14, true};
  EXPECT_DOUBLE_EQ(lin.value(0.0), 400.0);
  EXPECT_DOUBLE_EQ(lin.value(1.0), 1000.0);
  EXPECT_DOUBLE_EQ(lin.value(0.5), 700.0);
  EXPECT_NEAR(lg.value(0.0), 2e5, 1e-6);
  EXPECT_NEAR(lg.value(1.0) / 1e14, 1.0, 1e-12);
  EXPECT_NEAR(lg.value(0.5) / std::sqrt(2e5 * 1e14), 1.0, 1e-12);
}

TEST(SweepSettings, InvertedRangeNamesFileAndKey) {
  auto doc = drilos::ConfigFile::parse("[sweep.matrix]\nyoung_min = 9e6\nyoung_max = 6e6\n", "bad.toml");
  try {
    (void)pl::read_sweep_settings(doc.table("sweep"));
    FAIL() << "no error";
  } catch (const drilos::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("sweep.matrix.young_max"), std::string::npos) << m;
  }
}

TEST(SweepSettings, TheRangeFindingTableIsPartOfTheSweepSectionForEveryStage) {
  // drilos-sweep and drilos-simulate read a whole preset through read_sweep_settings: the
  // range finding's keys are known there (demo.toml has them) and checked
  auto doc = drilos::ConfigFile::parse(
      "[sweep]\nn_simulations = 4\n[sweep.range_finding]\nenabled = true\nmax_rounds = 1\n", "rf.toml");
  (void)pl::read_sweep_settings(doc.table("sweep"));
  EXPECT_NO_THROW(doc.finish());
  auto bad = drilos::ConfigFile::parse("[sweep.range_finding]\nwiden_factor = 0.5\n", "rf_bad.toml");
  EXPECT_THROW((void)pl::read_sweep_settings(bad.table("sweep")), drilos::Error);
}

TEST(SweepSettings, UnknownKeyAndBadValuesAreErrors) {
  auto doc = drilos::ConfigFile::parse("[sweep]\nn_simulations = 4\nn_simulation = 5\n", "typo.toml");
  (void)pl::read_sweep_settings(doc.table("sweep"));
  EXPECT_THROW(doc.finish(), drilos::Error);
  auto zero = drilos::ConfigFile::parse("[sweep]\nn_simulations = 0\n", "zero.toml");
  EXPECT_THROW((void)pl::read_sweep_settings(zero.table("sweep")), drilos::Error);
  auto mat = drilos::ConfigFile::parse("[sweep]\nmaterial = \"sand\"\n", "mat.toml");
  EXPECT_THROW((void)pl::read_sweep_settings(mat.table("sweep")), drilos::Error);
  auto neg = drilos::ConfigFile::parse("[sweep.coating]\nbond_strength_min = -1\n", "neg.toml");
  EXPECT_THROW((void)pl::read_sweep_settings(neg.table("sweep")), drilos::Error);
  // Settings round-trip through their TOML text
  const pl::SweepSettings s = small_sweep(9);
  auto again = drilos::ConfigFile::parse(pl::sweep_settings_toml(s), "roundtrip");
  const auto t = pl::read_sweep_settings(again.table("sweep"));
  again.finish();
  EXPECT_EQ(pl::sweep_settings_toml(t), pl::sweep_settings_toml(s));
}

TEST(Sweep, ResumedSweepEqualsUninterruptedAndSkipsFinishedSimulations) {
  const auto sim = small_simulation(true);
  const auto s = small_sweep(4);
  const auto d_full = fresh_dir("full"), d_cut = fresh_dir("cut");
  const auto full = pl::run_sweep(packing(), sim, s, opts(d_full, "p"));
  ASSERT_TRUE(full.complete);
  EXPECT_EQ(full.n_run_now, 4);
  // Interrupted after 1 simulation: no sweep.h5 yet, one run file
  auto cut = pl::run_sweep(packing(), sim, s, opts(d_cut, "p", 1));
  EXPECT_FALSE(cut.complete);
  EXPECT_FALSE(std::filesystem::exists(d_cut / "sweep.h5"));
  EXPECT_EQ(cut.records.size(), 1u);
  // Resume with another number of jobs: only the 3 missing simulations run
  auto s2 = s;
  s2.jobs = 2;
  cut = pl::run_sweep(packing(), sim, s2, opts(d_cut, "p"));
  ASSERT_TRUE(cut.complete);
  EXPECT_EQ(cut.n_run_now, 3);
  expect_same_records(d_cut / "sweep.h5", d_full / "sweep.h5");
  // A third call simulates nothing and assembles the same file from the run files
  const std::string second = slurp(d_cut / "sweep.h5");
  cut = pl::run_sweep(packing(), sim, s, opts(d_cut, "p"));
  EXPECT_EQ(cut.n_run_now, 0);
  EXPECT_TRUE(slurp(d_cut / "sweep.h5") == second) << "sweep.h5 assembled twice from the same runs differs";
  // The records carry curves and fits
  const auto rec = pl::read_sweep_records(d_full / "sweep.h5");
  ASSERT_EQ(rec.size(), 4u);
  for (const auto& r : rec) {
    EXPECT_EQ(r.pc.size(), sim.drainage.pc_steps.size()) << r.reason;
    if (r.status == pl::RunStatus::ok) {
      EXPECT_TRUE(std::isfinite(r.a) && std::isfinite(r.b) && std::isfinite(r.c));
    } else {
      EXPECT_FALSE(r.reason.empty());
    }
  }
  // Run files of this sweep are rejected by a sweep with other settings
  auto other = s;
  other.seed = 99;
  EXPECT_THROW((void)pl::run_sweep(packing(), sim, other, opts(d_full, "p")), drilos::Error);
  EXPECT_THROW((void)pl::run_sweep(packing(), sim, s, opts(d_full, "other packing")),
               drilos::Error);
}

TEST(Sweep, SweepFileDoesNotDependOnTheNumberOfJobs) {
  const auto sim = small_simulation(true);
  auto s = small_sweep(3);
  s.seed = 21;
  const auto d1 = fresh_dir("jobs1"), d2 = fresh_dir("jobs3");
  s.jobs = 1;
  ASSERT_TRUE(pl::run_sweep(packing(), sim, s, opts(d1, "p")).complete);
  s.jobs = 3;
  ASSERT_TRUE(pl::run_sweep(packing(), sim, s, opts(d2, "p")).complete);
  expect_same_records(d1 / "sweep.h5", d2 / "sweep.h5");
}

TEST(Sweep, FailedFitsAreRecordedWithTheirReasonAndExcludedFromTraining) {
  const auto sim = small_simulation();
  auto s = small_sweep(2);
  s.min_points_per_segment = 6;  // 8 pressure steps cannot give 6 points on each side
  const auto d = fresh_dir("fail");
  const auto r = pl::run_sweep(packing(), sim, s, opts(d, "p"));
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.n_ok, 0);
  EXPECT_EQ(r.n_failed, 2);
  const auto rec = pl::read_sweep_records(d / "sweep.h5");
  for (const auto& x : rec) {
    EXPECT_EQ(x.status, pl::RunStatus::fit_failed);
    EXPECT_NE(x.reason.find("simulation"), std::string::npos) << x.reason;
  }
  auto f = drilos::h5::File::open(d / "sweep.h5");
  EXPECT_FALSE(f.exists("inputs"));
  EXPECT_EQ(f.attr_int("/", "n_ok"), 0);
  try {
    (void)pl::train_stage(d / "sweep.h5", {}, d / "train");
    FAIL() << "trained on no data";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("n_ok"), std::string::npos) << e.what();
  }
}

// Every shipped preset is read whole and strictly (unknown keys anywhere are errors), and the
// paper preset keeps the paper's calibration settings (§2.6: 250 simulations, 200 trees,
// depth 50, seed 2, 80/20 split; 50 Pa pressure steps up to 10 kPa).
TEST(Presets, ShippedPresetsLoadWholeAndStrict) {
  setenv("DRILOS_DATA_DIR", (std::filesystem::path(DRILOS_SOURCE_DIR) / "data").c_str(), 1);
  for (const char* name : {"ci", "demo", "paper", "paper-diameters"}) {
    EXPECT_NO_THROW(drilos::pipeline::load_preset(name)) << name;
  }
  const auto paper = drilos::pipeline::load_preset("paper");
  EXPECT_EQ(paper.sweep.n_simulations, 250);
  EXPECT_EQ(paper.train.n_trees, 200);
  EXPECT_EQ(paper.train.max_depth, 50);
  EXPECT_EQ(paper.train.seed, 2u);
  EXPECT_DOUBLE_EQ(paper.train.test_fraction, 0.2);
  const auto& pc = paper.simulation.drainage.pc_steps;
  ASSERT_EQ(pc.size(), 200u);
  EXPECT_DOUBLE_EQ(pc.front(), 50.0);
  EXPECT_DOUBLE_EQ(pc.back(), 10000.0);
}

// A resume with other settings or another packing is refused, and the message names what
// changed (the run files record the settings they were made with)
TEST(Sweep, RefusedResumeNamesTheChangedKey) {
  const auto sim = small_simulation(true);
  const auto s = small_sweep(2);
  const auto d = fresh_dir("refused");
  (void)pl::run_sweep(packing(), sim, s, opts(d, "p", 1));
  auto message = [&](const pl::SweepSettings& ss, const std::string& hash) -> std::string {
    try {
      (void)pl::run_sweep(packing(), sim, ss, opts(d, hash, 0));
    } catch (const drilos::Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  auto other = s;
  other.seed = 99;
  std::string m = message(other, "p");
  EXPECT_NE(m.find("run_00000.h5"), std::string::npos) << m;
  EXPECT_NE(m.find("changed: sweep.seed: 11 → 99"), std::string::npos) << m;
  m = message(s, "q");
  EXPECT_NE(m.find("input.packing: p → q"), std::string::npos) << m;
}

// A run the DEM stops on an exploding motion is begun again with half the time step's safety
// factor, at most kMaxDtHalvings times; other errors, and runs on a fixed time step, are not.
TEST(Sweep, AnExplodingRunIsBegunAgainWithHalfTheTimeStepSafetyFactor) {
  using drilos::core::DemHealthError;
  using drilos::core::RunResult;
  using drilos::core::SimulationSettings;
  SimulationSettings s;
  s.dem.dt_safety = 0.8;
  std::vector<double> seen;
  std::int64_t halvings = -1;
  // explodes above a factor of 0.3: runs at 0.8, 0.4, then 0.2
  const RunResult r = drilos::pipeline::run_with_smaller_steps(
      s,
      [&](const SimulationSettings& set) {
        seen.push_back(set.dem.dt_safety);
        if (set.dem.dt_safety > 0.3) throw DemHealthError("dem: step 9: particle 3: exploding motion");
        RunResult ok;
        ok.completed = true;
        return ok;
      },
      halvings);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(halvings, 2);
  EXPECT_EQ(seen, (std::vector<double>{0.8, 0.4, 0.2}));

  // always exploding: kMaxDtHalvings + 1 runs, then the error
  seen.clear();
  const auto always = [&](const SimulationSettings& set) -> RunResult {
    seen.push_back(set.dem.dt_safety);
    throw DemHealthError("dem: exploding motion");
  };
  EXPECT_THROW(drilos::pipeline::run_with_smaller_steps(s, always, halvings), DemHealthError);
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(drilos::pipeline::kMaxDtHalvings + 1));
  EXPECT_EQ(halvings, drilos::pipeline::kMaxDtHalvings);

  // a fixed time step: a smaller safety factor would change nothing, so no second run
  seen.clear();
  SimulationSettings fixed = s;
  fixed.dem.fixed_dt_s = 1e-6;
  EXPECT_THROW(drilos::pipeline::run_with_smaller_steps(fixed, always, halvings), DemHealthError);
  EXPECT_EQ(seen.size(), 1u);
  EXPECT_EQ(halvings, 0);

  // any other error: no second run
  int calls = 0;
  EXPECT_THROW(drilos::pipeline::run_with_smaller_steps(
                   s,
                   [&](const SimulationSettings&) -> RunResult {
                     ++calls;
                     throw drilos::Error("packing.h5: bad radius");
                   },
                   halvings),
               drilos::Error);
  EXPECT_EQ(calls, 1);
}
