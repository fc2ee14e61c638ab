// Range finding before a sweep: probes at the corners and centre of the ranges, widening on
// a log scale towards targets outside the probes' response, limits, the verdict, resume.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "../../../pipeline/src/report_evidence.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/packing_input.hpp"
#include "drilos/pipeline/range_finding.hpp"

namespace pl = drilos::pipeline;
namespace core = drilos::core;

namespace {

const core::Packing& packing() {
  static const core::Packing p = core::load_packing(std::string(DRILOS_SOURCE_DIR) + "/tests/e2e/data/fcc_small.txt");
  return p;
}

core::SimulationSettings simulation() {
  core::SimulationSettings s;
  s.drainage.pc_steps = {1500, 3000, 4500, 6000, 7500, 9000, 10500, 12000};
  s.equilibrium_max_steps = 400;
  s.permeability = s.tortuosity = s.section = false;
  s.laser_points = 64;
  return s;
}

pl::SweepSettings sweep() {
  pl::SweepSettings s;
  s.min_points_per_segment = 3;
  return s;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("drilos_range_finding_" + name);
  std::filesystem::remove_all(d);
  return d;
}

drilos::calib::MacroParameters target_of(const pl::SimulationRecord& r, double scale) {
  drilos::calib::MacroParameters t;
  t.a = r.a * scale;
  t.b = r.b * scale;
  t.c = r.c * scale;
  t.se_a = std::abs(t.a) * 1e-3;
  t.se_b = std::abs(t.b) * 1e-3;
  t.se_c = std::abs(t.c) * 1e-3;
  return t;
}

// One probe round, no widening
pl::RangeFindingSettings one_round() {
  pl::RangeFindingSettings rf;
  rf.enabled = true;
  rf.max_rounds = 0;
  return rf;
}

// A target far outside any response (the probes are what is tested, not the verdict)
drilos::calib::MacroParameters far_target() {
  drilos::calib::MacroParameters t;
  t.a = 1e-3, t.b = 1e-3, t.c = 1.0, t.se_a = t.se_b = t.se_c = 1e-9;
  return t;
}

}  // namespace

TEST(RangeFinding, TargetsInsideTheFirstProbesKeepTheRanges) {
  // The centre's own response lies inside the span of the corners-and-centre probes
  const auto sim = simulation();
  const auto s = sweep();
  const pl::SimulationRecord centre = pl::run_one(packing(), sim, s, 0, {7.5e6, 700.0});
  ASSERT_EQ(centre.status, pl::RunStatus::ok) << centre.reason;
  std::ostringstream log;
  const auto dir = fresh_dir("inside");
  const auto r = pl::find_ranges(packing(), sim, s, {}, target_of(centre, 1.0), dir, "hash", log);
  EXPECT_TRUE(r.reached) << log.str();
  EXPECT_EQ(r.rounds, 0);
  EXPECT_EQ(r.probes.size(), 5u);
  EXPECT_EQ(r.found.young_min_Pa, s.matrix.young_min_Pa);
  EXPECT_EQ(r.found.bond_strength_max_Pa, s.matrix.bond_strength_max_Pa);
  EXPECT_TRUE(std::filesystem::exists(dir / "ranges.toml"));
  const auto found = pl::read_found_ranges(dir / "ranges.toml");
  EXPECT_EQ(found.young_max_Pa, s.matrix.young_max_Pa);
  std::filesystem::remove_all(dir);
}

TEST(RangeFinding, UnreachableTargetsWidenByTheFactorUpToTheLimitsAndSaySo) {
  const auto sim = simulation();
  const auto s = sweep();
  const pl::SimulationRecord centre = pl::run_one(packing(), sim, s, 0, {7.5e6, 700.0});
  ASSERT_EQ(centre.status, pl::RunStatus::ok) << centre.reason;
  pl::RangeFindingSettings rf;
  rf.enabled = true;
  rf.max_rounds = 2;
  rf.young_min_Pa = 1e6;  // limit reached in the second widening: 6e6 / 10 = 6e5 → 1e6
  const auto target = target_of(centre, 1e6);  // a million times the response: unreachable
  const auto dir = fresh_dir("widen");
  std::ostringstream log;
  const auto r = pl::find_ranges(packing(), sim, s, rf, target, dir, "hash", log);
  EXPECT_FALSE(r.reached);
  EXPECT_EQ(r.rounds, 2);
  EXPECT_EQ(r.probes.size(), 15u);
  // Round 1: a decade each way; round 2: another, clamped at the young limit
  EXPECT_DOUBLE_EQ(r.found.young_min_Pa, 1e6);
  EXPECT_DOUBLE_EQ(r.found.young_max_Pa, 9e7);           // 9e6 × 100, clamped at the default limit 9e7
  EXPECT_DOUBLE_EQ(r.found.bond_strength_min_Pa, 10.0);   // 400 / 100, clamped at the default limit 10
  EXPECT_DOUBLE_EQ(r.found.bond_strength_max_Pa, 1e5);    // 1000 × 100
  EXPECT_TRUE(r.found.young_log && r.found.bond_strength_log);
  // The verdict names the nearest reachable response
  EXPECT_NE(log.str().find("nearest probe"), std::string::npos) << log.str();
  EXPECT_GT(r.nearest_objective, 0.9);
  // An interrupted range finding resumes from its probe files: the same result, no new run
  const auto first_probe = dir / "probes" / "probe_00000.h5";
  const auto stamp = std::filesystem::last_write_time(first_probe);
  std::filesystem::remove(dir / "ranges.toml");
  std::ostringstream log2;
  const auto again = pl::find_ranges(packing(), sim, s, rf, target, dir, "hash", log2);
  EXPECT_EQ(std::filesystem::last_write_time(first_probe), stamp);
  ASSERT_EQ(again.probes.size(), r.probes.size());
  for (std::size_t k = 0; k < r.probes.size(); ++k) {
    EXPECT_EQ(again.probes[k].params, r.probes[k].params) << k;
    EXPECT_EQ(again.probes[k].a, r.probes[k].a) << k;
  }
  EXPECT_EQ(again.found.young_max_Pa, r.found.young_max_Pa);
  // The report says so plainly: the found ranges, the targets outside, the nearest probe
  std::ostringstream md;
  pl::evidence::range_finding(md, dir / "ranges.toml");
  EXPECT_NE(md.str().find("found: E 1e+06"), std::string::npos) << md.str();
  EXPECT_NE(md.str().find("**no**"), std::string::npos) << md.str();
  EXPECT_NE(md.str().find("not all reachable"), std::string::npos) << md.str();
  // Probes of another packing are refused, naming the file
  std::ostringstream log3;
  EXPECT_THROW(pl::find_ranges(packing(), sim, s, rf, target, dir, "other", log3), std::exception);
  std::filesystem::remove_all(dir);
}

TEST(RangeFinding, ProbesRunInParallelGiveTheSequentialProbesBitForBit) {
  const auto sim = simulation();
  auto s = sweep();
  const pl::RangeFindingSettings rf = one_round();
  const drilos::calib::MacroParameters t = far_target();
  std::ostringstream log;
  s.jobs = 1;
  const auto d1 = fresh_dir("jobs1");
  const auto one = pl::find_ranges(packing(), sim, s, rf, t, d1, "hash", log);
  s.jobs = 2;
  const auto d2 = fresh_dir("jobs2");
  const auto two = pl::find_ranges(packing(), sim, s, rf, t, d2, "hash", log);
  ASSERT_EQ(one.probes.size(), 5u);
  ASSERT_EQ(two.probes.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(two.probes[k].params, one.probes[k].params) << k;
    EXPECT_EQ(two.probes[k].strain, one.probes[k].strain) << k;
    EXPECT_EQ(two.probes[k].a, one.probes[k].a) << k;
  }
  std::filesystem::remove_all(d1);
  std::filesystem::remove_all(d2);
}

TEST(ReportEvidence, SweepSpanAgainstTheTargetsAndTheCappedStepsAreCounted) {
  // Three usable draws with b < 0 against a target b > 0, one failed draw; 4 capped steps
  std::vector<pl::SimulationRecord> recs(4);
  const double a[3] = {1e-6, 2e-6, 3e-6}, b[3] = {-1e-7, -2e-7, -3e-7};
  for (int k = 0; k < 3; ++k) {
    recs[k].a = a[k], recs[k].b = b[k], recs[k].c = 1e-3;
    recs[k].pc = {100, 200, 300};
    recs[k].n_unconverged = k;  // 0 + 1 + 2
  }
  recs[3].status = pl::RunStatus::run_failed;
  recs[3].a = 1.0;  // a failed draw's numbers never enter the span
  recs[3].pc = {100};
  recs[3].n_unconverged = 1;
  drilos::calib::MacroParameters t;
  t.a = 2.5e-6, t.se_a = 1e-7, t.b = 1e-6, t.se_b = 1e-8, t.c = 1e-3, t.se_c = 1e-4;
  std::ostringstream md;
  pl::evidence::response(md, recs, t);
  const std::string s = md.str();
  EXPECT_NE(s.find("| a | 2.5e-06 ± 1e-07 | 1e-06 … 3e-06 | yes |"), std::string::npos) << s;
  EXPECT_NE(s.find("| b | 1e-06 ± 1e-08 | -3e-07 … -1e-07 | **no** |"), std::string::npos) << s;
  EXPECT_NE(s.find("4 of 10 pressure steps hit the DEM step cap (in 3 of 4 draws)"), std::string::npos) << s;
}

TEST(ReportEvidence, EachTargetOutOfReachNamesItsSideTheNearestDrawAndTheSwellingDraws) {
  // a within reach; b > 0 measured, every draw b < 0; c above every draw
  std::vector<pl::SimulationRecord> recs(3);
  const double a[3] = {1e-6, 2e-6, 3e-6}, b[3] = {-1e-7, -2e-7, -3e-7}, c[3] = {1e-3, 4e-3, 2e-3};
  for (int k = 0; k < 3; ++k) {
    recs[k].index = 10 + k;
    recs[k].a = a[k], recs[k].b = b[k], recs[k].c = c[k];
    recs[k].params = {1e5 * (k + 1), 100.0 * (k + 1)};
    recs[k].pc = {100};
  }
  drilos::calib::MacroParameters t;
  t.a = 2.5e-6, t.se_a = 1e-7, t.b = 1e-6, t.se_b = 1e-8, t.c = 1e-2, t.se_c = 1e-3;
  std::ostringstream md;
  const auto inside = pl::evidence::response(md, recs, t, {"matrix_young_Pa", "matrix_bond_strength_Pa"});
  const std::string s = md.str();
  EXPECT_TRUE(inside[0]);
  EXPECT_FALSE(inside[1]);
  EXPECT_FALSE(inside[2]);
  EXPECT_EQ(s.find("- **a**"), std::string::npos) << s;
  // b: nearest draw 10 (b −1e-7: (1e-6 + 1e-7) / 1e-8 = 110 se), all three swell
  EXPECT_NE(s.find("- **b**: the target lies above every usable draw; the nearest, -1e-07, is 110 se from the mean "
                   "(draw 10, matrix_young_Pa 1e+05, matrix_bond_strength_Pa 100). b < 0 in 3 of 3 draws"),
            std::string::npos)
      << s;
  // c: nearest draw 11 (4e-3: 6e-3 / 1e-3 = 6 se)
  EXPECT_NE(s.find("- **c**: the target lies above every usable draw; the nearest, 0.004, is 6 se from the mean "
                   "(draw 11, matrix_young_Pa 2e+05, matrix_bond_strength_Pa 200)."),
            std::string::npos)
      << s;
}

TEST(ReportEvidence, EachReSimulationMissIsOutOfReachAForestErrorOrTheObjectivesCompromise) {
  drilos::calib::MacroParameters t;
  t.a = 1.0, t.se_a = 0.1, t.b = 1.0, t.se_b = 0.1, t.c = 1.0, t.se_c = 0.1;
  std::ostringstream md;
  // a within (no line); b out of the sweep's reach; c: forest within se, re-simulation not
  pl::evidence::misses(md, {1.05, 0.5, 1.5}, {1.0, 0.5, 1.02}, t, {true, false, true}, 0.2);
  std::string s = md.str();
  EXPECT_EQ(s.find("- **a**"), std::string::npos) << s;
  EXPECT_NE(s.find("- **b**: out of the sweep's reach"), std::string::npos) << s;
  EXPECT_NE(s.find("- **c**: inside the sweep's span, and the forest predicted 1.02 at the optimum (within se); the "
                   "re-simulation gives 1.5: the forest's error at that point."),
            std::string::npos)
      << s;
  // the forest's prediction out of se as well: the compromise of Eq. 8
  md.str("");
  pl::evidence::misses(md, {1.0, 1.0, 1.4}, {1.0, 1.0, 1.3}, t, {true, true, true}, 0.05);
  s = md.str();
  EXPECT_NE(s.find("- **c**: inside the sweep's span, but the forest's prediction at the optimum, 1.3, is 3 se from "
                   "the mean too: the Eq. 8 optimum trades it against the other values (objective 5 %)."),
            std::string::npos)
      << s;
  // all within: nothing
  md.str("");
  pl::evidence::misses(md, {1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}, t, {true, true, true}, 0.0);
  EXPECT_TRUE(md.str().empty());
}

TEST(ReportEvidence, ThroatClassesOfEachStagesPackingAreTabulatedAsFractions) {
  // Two stages' run files with hand-set class counts; a stage without its run file is left out
  const auto dir = fresh_dir("fig6");
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, std::vector<std::int64_t> counts) {
    auto f = drilos::h5::File::create(dir / name);
    f.create_group("run");
    f.write<std::int64_t>("run/throat_class_count", counts, "1");
    f.close();
  };
  write("m.h5", {1, 98, 1, 0});
  write("c.h5", {0, 50, 25, 25});
  std::ostringstream md;
  pl::evidence::throat_classes(md, dir / "figures", {"matrix", "coated", "missing"},
                               {dir / "m.h5", dir / "c.h5", dir / "none.h5"}, {});
  const std::string s = md.str();
  EXPECT_NE(s.find("| class | matrix | coated |"), std::string::npos) << s;
  EXPECT_NE(s.find("| P2 1e-5 … 1e-4 m | 98 (98 %) | 50 (50 %) |"), std::string::npos) << s;
  EXPECT_NE(s.find("| P4 < 1.3e-6 m | 0 (0 %) | 25 (25 %) |"), std::string::npos) << s;
  EXPECT_EQ(s.find("missing"), std::string::npos) << s;
  EXPECT_TRUE(std::filesystem::exists(dir / "figures" / "fig6.dat"));
  std::filesystem::remove_all(dir);
}

TEST(RangeFinding, ProbesInsideTheFoundRangesAreReadBackAndBecomeSweepDrawsAfterTheSampledOnes) {
  const auto sim = simulation();
  auto s = sweep();
  const pl::RangeFindingSettings rf = one_round();
  const drilos::calib::MacroParameters t = far_target();
  std::ostringstream log;
  const auto dir = fresh_dir("reuse");
  const auto r = pl::find_ranges(packing(), sim, s, rf, t, dir / "ranges", "hash", log);
  ASSERT_EQ(r.probes.size(), 5u);
  // Read back from ranges.toml and the probe files: the same simulations, probe k at index k
  const auto probes = pl::read_probes(dir / "ranges", sim, s.material, "hash");
  ASSERT_EQ(probes.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(probes[k].index, static_cast<std::int64_t>(k));
    EXPECT_EQ(probes[k].params, r.probes[k].params) << k;
    EXPECT_EQ(probes[k].strain, r.probes[k].strain) << k;
    EXPECT_EQ(probes[k].a, r.probes[k].a) << k;
  }
  // Another packing's or other settings' probes are refused, naming the file
  try {
    pl::read_probes(dir / "ranges", sim, s.material, "other");
    ADD_FAILURE() << "no error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("probe_00000.h5"), std::string::npos) << e.what();
  }
  // Inside the ranges: all five (corners and centre); a narrower young range keeps the centre
  EXPECT_EQ(pl::probes_inside(probes, r.found).size(), 5u);
  auto twice = probes;  // a corner probed again in a later round is one draw
  twice.push_back(probes[0]);
  twice.back().index = 5;
  EXPECT_EQ(pl::probes_inside(twice, r.found).size(), 5u);
  pl::MaterialRanges narrow = r.found;
  narrow.young_min_Pa = 7e6, narrow.young_max_Pa = 8e6;
  const auto centre = pl::probes_inside(probes, narrow);
  ASSERT_EQ(centre.size(), 1u);
  EXPECT_EQ(centre[0].index, 4);

  // A sweep of 3 sampled draws plus the 5 probes: 8 draws, the probes after the sampled ones
  s.n_simulations = 3;
  pl::SweepOptions so{.sweep_dir = dir / "sweep", .packing_hash = "hash", .packing_source = "fcc_small"};
  so.reused = probes;
  for (auto& p : so.reused) p.probe = p.index;
  const auto sweep = pl::run_sweep(packing(), sim, s, so);
  ASSERT_TRUE(sweep.complete);
  EXPECT_EQ(sweep.n_run_now, 3);  // the probes are not simulated again
  const auto recs = pl::read_sweep_records(sweep.sweep_file);
  ASSERT_EQ(recs.size(), 8u);
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(recs[i].index, static_cast<std::int64_t>(i));
    EXPECT_EQ(recs[i].probe, i < 3 ? -1 : static_cast<std::int64_t>(i - 3)) << i;
  }
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(recs[3 + k].params, probes[k].params) << k;
    EXPECT_EQ(recs[3 + k].a, probes[k].a) << k;
    EXPECT_EQ(recs[3 + k].strain, probes[k].strain) << k;
  }
  EXPECT_EQ(pl::read_sweep_n_ok(sweep.sweep_file), sweep.n_ok);
  EXPECT_EQ(sweep.n_ok + sweep.n_failed, 8);
  // A reused simulation outside the sweep's ranges is an error, not a silent training row
  pl::SweepOptions bad = so;
  bad.sweep_dir = dir / "sweep_bad";
  bad.reused[0].params[0] = 1e9;
  EXPECT_THROW(pl::run_sweep(packing(), sim, s, bad), drilos::Error);
  std::filesystem::remove_all(dir);
}

TEST(RangeFinding, ACornerAlreadyAtItsLimitsIsNotSimulatedAgainInTheNextRound) {
  // Limits at the lower ends of the ranges: the widened round's lower corner is round 0's
  const auto sim = simulation();
  const auto s = sweep();
  pl::RangeFindingSettings rf = one_round();
  rf.max_rounds = 1;
  rf.young_min_Pa = s.matrix.young_min_Pa;
  rf.bond_strength_min_Pa = s.matrix.bond_strength_min_Pa;
  const auto dir = fresh_dir("corner");
  std::ostringstream log;
  const auto r = pl::find_ranges(packing(), sim, s, rf, far_target(), dir, "hash", log);
  ASSERT_EQ(r.probes.size(), 10u) << log.str();
  EXPECT_EQ(r.probes[5].params, r.probes[0].params);
  EXPECT_EQ(r.probes[5].strain, r.probes[0].strain);
  EXPECT_EQ(r.probes[5].a, r.probes[0].a);
  EXPECT_NE(log.str().find("probe 5 (round 1)"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("(the simulation of probe 0)"), std::string::npos) << log.str();
  // Its file is there (a resumed range finding and read_probes find all ten), one draw of two
  const auto probes = pl::read_probes(dir, sim, s.material, "hash");
  ASSERT_EQ(probes.size(), 10u);
  EXPECT_EQ(probes[5].index, 5);
  EXPECT_EQ(pl::probes_inside(probes, r.found).size(), 9u);
  std::filesystem::remove_all(dir);
}
