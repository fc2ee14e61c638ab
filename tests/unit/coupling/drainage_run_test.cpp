// The coupled DEM–2PFV drainage loop and its rigid (invasion-only) mode on small seeded
// packings: monotone saturation, trapping, shrinkage, force balance, determinism, resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>
#include <sstream>
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/drainage_run.hpp"
#include "drilos/core/packing_input.hpp"
#include "test_scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace drilos::core;

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("drilos_coupling_" + name + "_" +
                                                  std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

Packing small_packing(std::uint64_t seed = 7) {
  drilos::test::SceneSettings sc;
  sc.cells_x = 4;
  sc.cells_y = 4;
  sc.cells_z = 3;
  sc.seed = seed;
  return drilos::test::fcc_packing(sc);
}

// Soft, strongly bonded grains: the saturated sample compresses elastically under suction
// well above the laser line's resolution on this small lattice.
SimulationSettings coupled_settings() {
  SimulationSettings s;
  s.drainage.pc_steps = DrainageSettings::default_pc_steps(200.0, 5000.0, 600.0);
  s.equilibrium_check_interval = 200;
  s.equilibrium_max_steps = 6000;
  s.section = false;  // pixel rasterisation is not what these tests check
  s.materials[kMatrix].young_Pa = 1.0e6;
  s.materials[kMatrix].bond_strength_Pa = 1.0e6;
  return s;
}

// Fields that must match between two runs of the same problem (wall times excluded).
void expect_same_records(const std::vector<StepRecord>& a, const std::vector<StepRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].pc, b[k].pc) << k;
    EXPECT_EQ(a[k].saturation, b[k].saturation) << k;
    EXPECT_EQ(a[k].strain, b[k].strain) << k;
    EXPECT_EQ(a[k].porosity, b[k].porosity) << k;
    EXPECT_EQ(a[k].cracks_cum, b[k].cracks_cum) << k;
    EXPECT_EQ(a[k].equilibrium_steps, b[k].equilibrium_steps) << k;
    EXPECT_EQ(a[k].n_bridges, b[k].n_bridges) << k;
    EXPECT_EQ(a[k].fluid_force, b[k].fluid_force) << k;
    EXPECT_EQ(a[k].time_s, b[k].time_s) << k;
  }
}

// Counts trapped water pores that drained during an invasion (must stay 0).
struct TrapWatch {
  std::int64_t violations = 0, trapped_seen = 0;
  void operator()(const StepView& v) {
    for (std::size_t p = 0; p < v.phase_before.size(); ++p) {
      if (v.phase_before[p] != kWater || !v.trapped_before[p]) continue;
      ++trapped_seen;
      if (v.phase_invaded[p] != kWater) ++violations;
    }
  }
};

// ---------------------------------------------------------------------------------------
// Rigid mode
// ---------------------------------------------------------------------------------------

class RigidDrainage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    packing_ = new Packing(small_packing());
    settings_ = new SimulationSettings();
    settings_->rigid = true;
    settings_->section = false;
    settings_->drainage.pc_steps = DrainageSettings::default_pc_steps(250.0, 12000.0, 250.0);
    RunOptions o;
    watch_ = new TrapWatch();
    o.on_step = [](const StepView& v) { (*watch_)(v); };
    result_ = new RunResult(run_drainage(*packing_, *settings_, o));
  }
  static void TearDownTestSuite() {
    delete packing_;
    delete settings_;
    delete result_;
    delete watch_;
  }
  static Packing* packing_;
  static SimulationSettings* settings_;
  static RunResult* result_;
  static TrapWatch* watch_;
};
Packing* RigidDrainage::packing_ = nullptr;
SimulationSettings* RigidDrainage::settings_ = nullptr;
RunResult* RigidDrainage::result_ = nullptr;
TrapWatch* RigidDrainage::watch_ = nullptr;

TEST_F(RigidDrainage, SaturationNeverIncreasesWithPc) {
  const auto& st = result_->steps;
  ASSERT_EQ(st.size(), settings_->drainage.pc_steps.size());
  EXPECT_GT(st.front().saturation, 0.99);  // 250 Pa drains nothing between 0.1 mm spheres
  EXPECT_LT(st.back().saturation, 0.8);    // 12 kPa exceeds the lattice's entry pressures
  for (std::size_t k = 1; k < st.size(); ++k)
    EXPECT_LE(st[k].saturation, st[k - 1].saturation) << "step " << k;
}

TEST_F(RigidDrainage, TrappedWaterNeverDrains) {
  EXPECT_EQ(watch_->violations, 0);
}

TEST_F(RigidDrainage, ParticlesDoNotMove) {
  for (std::size_t i = 0; i < packing_->size(); ++i)
    EXPECT_EQ(result_->final_position[i], packing_->position[i]);
  for (const auto& r : result_->steps) EXPECT_EQ(r.strain, 0.0);
}

TEST_F(RigidDrainage, IsDeterministic) {
  const RunResult again = run_drainage(*packing_, *settings_);
  EXPECT_EQ(again.final_hash, result_->final_hash);
  expect_same_records(again.steps, result_->steps);
}

// Textural pores in a run: the run scales the network it drains (the step-by-step
// saturation is the invasion of the textural network built here from the same fixed
// positions), and with primaries five times finer than the lattice's spheres the blocks
// (aggregates) keep much of their water where the resolved lattice drains almost fully.
TEST(TexturalPores, ARigidDrainageInvadesTheTexturalNetworkAndKeepsTheAggregatesWetter) {
  const Packing p = small_packing();
  SimulationSettings s;
  s.rigid = true;
  s.section = false;
  s.permeability = false;
  s.tortuosity = false;
  s.drainage.pc_steps = DrainageSettings::default_pc_steps(1000.0, 12000.0, 1000.0);
  const RunResult resolved = run_drainage(p, s);
  s.textural.enabled = true;
  s.textural.coarse_diameter_m = 0.2 * 2.0 * 0.88e-4;  // ≤ 0.2 × the smallest lattice diameter
  const RunResult textural = run_drainage(p, s);
  PoreNetwork net = build_pore_network(p.position, p.radius, p.box_lo, p.box_hi);
  const TexturalCount n = apply_textural_pores(net, textural_groups(p, s.textural));
  EXPECT_GT(n.throats, net.n_throats() / 4);  // 8 blocks of a lattice: most throats lie inside one
  DrainageState st = saturated_state(net, s.drainage);
  ASSERT_EQ(textural.steps.size(), s.drainage.pc_steps.size());
  for (std::size_t k = 0; k < s.drainage.pc_steps.size(); ++k) {
    invade(net, st, s.drainage.pc_steps[k], s.drainage);
    EXPECT_DOUBLE_EQ(textural.steps[k].saturation, saturation(net, st, s.drainage)) << "step " << k;
    // each step records how many elements of its (rigid: the same) network were scaled
    EXPECT_EQ(textural.steps[k].n_textural_throats, n.throats) << "step " << k;
    EXPECT_EQ(textural.steps[k].n_textural_pores, n.pores) << "step " << k;
    EXPECT_EQ(resolved.steps[k].n_textural_throats, 0) << "step " << k;
  }
  const double sw_resolved = resolved.steps.back().saturation, sw = textural.steps.back().saturation;
  EXPECT_LT(sw_resolved, 0.1);  // 12 kPa drains the resolved lattice
  EXPECT_GT(sw, 0.2);           // ... and not the blocks' textural pores
}

// No air–water interface exists before the first invasion: the first step with drained
// pores is the first with a positive meniscus-driven net force or bridges.
// The wall-throat setting reaches the run's networks: YADE's inscribed radius on the box-face
// throats (larger than the exact flat-wall MS-P radius) lets air in along the walls earlier.
TEST_F(RigidDrainage, InscribedWallThroatsDrainAtLeastAsEarly) {
  SimulationSettings s = *settings_;
  s.wall_throat_radius = WallThroatRadius::inscribed;
  const RunResult yade_like = run_drainage(*packing_, s);
  ASSERT_EQ(yade_like.steps.size(), result_->steps.size());
  double most = 0.0;
  for (std::size_t k = 0; k < result_->steps.size(); ++k) {
    EXPECT_LE(yade_like.steps[k].saturation, result_->steps[k].saturation + 1e-12) << "pc " << result_->steps[k].pc;
    most = std::max(most, result_->steps[k].saturation - yade_like.steps[k].saturation);
  }
  EXPECT_GT(most, 0.01);
}

TEST_F(RigidDrainage, BridgesOnlyAfterDrainage) {
  for (const auto& r : result_->steps)
    if (r.saturation > 0.999999) {
      EXPECT_EQ(r.n_bridges, 0) << "pc " << r.pc;
    }
}

// ---------------------------------------------------------------------------------------
// Bridges on the network
// ---------------------------------------------------------------------------------------

TEST(PendularBridges, DryEdgesAreExactlyTheEdgesWhosePoresAllHoldAir) {
  const Packing p = small_packing(3);
  const PoreNetwork net = build_pore_network(p.position, p.radius, p.box_lo, p.box_hi);
  // Half the pores air, chosen by a fixed pattern
  std::vector<std::uint8_t> phase(static_cast<std::size_t>(net.n_pores()), kWater);
  for (std::size_t q = 0; q < phase.size(); ++q)
    if (net.pore_centre[q].z() > 0.4 * p.box_hi.z()) phase[q] = kAir;
  std::vector<std::array<std::int32_t, 2>> edges;
  dry_edges(net, phase, edges);
  ASSERT_FALSE(edges.empty());
  // Brute force: for every particle pair of every pore, dry iff no pore holding both is water
  std::map<std::pair<int, int>, bool> wet;
  for (std::size_t q = 0; q < phase.size(); ++q) {
    const auto& v = net.pore_vertex[q];
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        if (v[a] < 0 || v[b] < 0) continue;
        const auto key = std::make_pair(std::min(v[a], v[b]), std::max(v[a], v[b]));
        wet[key] = wet[key] || phase[q] == kWater;
      }
  }
  std::size_t n_dry = 0;
  for (const auto& [k, w] : wet) n_dry += w ? 0 : 1;
  EXPECT_EQ(edges.size(), n_dry);
  EXPECT_TRUE(std::is_sorted(edges.begin(), edges.end()));  // (i, j) order: a reproducible force sum
  for (const auto& e : edges) {
    ASSERT_LT(e[0], e[1]);
    EXPECT_FALSE(wet.at({e[0], e[1]}));
  }
}

TEST(PendularBridges, ForcesAreEqualOppositeAndAttractive) {
  std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(2.01e-4, 0, 0), Vec3(0, 2.0e-4, 0)};
  std::vector<double> rad = {1e-4, 1e-4, 1e-4};
  std::vector<std::array<std::int32_t, 2>> edges = {{0, 1}, {0, 2}};
  std::vector<Vec3> f(3, Vec3::Zero());
  const BridgeSummary s = add_bridge_forces(edges, pos, rad, 3000.0, 0.0728, BridgeLaw::laplace_young, f);
  EXPECT_EQ(s.n_bridges, 2);
  EXPECT_LT((f[0] + f[1] + f[2]).norm(), 1e-18);
  EXPECT_GT(f[0].x(), 0.0);  // pulled towards sphere 1
  EXPECT_LT(f[1].x(), 0.0);
  EXPECT_GT(f[0].y(), 0.0);  // and towards sphere 2
  // At contact: the pair law at zero gap, below its small-bridge limit 2π γ R* (R* = R)
  EXPECT_DOUBLE_EQ(-f[2].y(), pendular_bridge(1e-4, 1e-4, 0.0, 3000.0, 0.0728).force);
  EXPECT_LT(-f[2].y(), 2.0 * std::numbers::pi * 0.0728 * 1e-4);
  EXPECT_GT(-f[2].y(), 0.5 * 2.0 * std::numbers::pi * 0.0728 * 1e-4);
  // Beyond rupture nothing
  std::vector<Vec3> far = {Vec3(0, 0, 0), Vec3(3e-4, 0, 0)};
  std::vector<Vec3> g(2, Vec3::Zero());
  EXPECT_EQ(add_bridge_forces({{0, 1}}, far, {1e-4, 1e-4}, 3000.0, 0.0728, BridgeLaw::laplace_young, g).n_bridges, 0);
}

// A solver kept across calls (one suction) gives exactly the per-call solver's forces.
TEST(PendularBridges, KeptSolverGivesThePerCallForces) {
  std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(1.6e-4, 0, 0), Vec3(0, 1.75e-4, 0), Vec3(1.5e-4, 1.4e-4, 1e-5)};
  std::vector<double> rad = {0.8e-4, 0.8e-4, 0.9e-4, 0.6e-4};
  std::vector<std::array<std::int32_t, 2>> edges = {{0, 1}, {0, 2}, {1, 3}, {2, 3}};
  BridgeSolver kept(4000.0, 0.0728);
  for (int call = 0; call < 3; ++call) {
    std::vector<Vec3> a(4, Vec3::Zero()), b(4, Vec3::Zero());
    const auto sa = add_bridge_forces(edges, pos, rad, 4000.0, 0.0728, BridgeLaw::laplace_young, a);
    const auto sb = add_bridge_forces(edges, pos, rad, kept, b);
    EXPECT_GE(sa.n_bridges, 3);
    EXPECT_EQ(sa.n_bridges, sb.n_bridges);
    EXPECT_EQ(sa.total_force, sb.total_force);
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], b[i]);
    for (auto& p : pos) p *= 1.0 + 0.01 * (call + 1);  // the grains move apart between calls
  }
}

// ---------------------------------------------------------------------------------------
// Coupled mode
// ---------------------------------------------------------------------------------------

class CoupledDrainage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    packing_ = new Packing(small_packing());
    settings_ = new SimulationSettings(coupled_settings());
    watch_ = new TrapWatch();
    dir_ = new fs::path(temp_dir("coupled_full"));
    RunOptions o;
    o.out_dir = *dir_;
    o.packing_hash = "test";
    o.on_step = [](const StepView& v) { (*watch_)(v); };
    result_ = new RunResult(run_drainage(*packing_, *settings_, o));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete packing_;
    delete settings_;
    delete result_;
    delete watch_;
    delete dir_;
  }
  // Options of a run into `dir` that stops after 3 steps (its checkpoint then resumes)
  static RunOptions interrupted(const fs::path& dir) {
    RunOptions o;
    o.out_dir = dir;
    o.packing_hash = "test";
    o.stop_after = 3;
    return o;
  }
  static Packing* packing_;
  static SimulationSettings* settings_;
  static RunResult* result_;
  static TrapWatch* watch_;
  static fs::path* dir_;
};
Packing* CoupledDrainage::packing_ = nullptr;
SimulationSettings* CoupledDrainage::settings_ = nullptr;
RunResult* CoupledDrainage::result_ = nullptr;
TrapWatch* CoupledDrainage::watch_ = nullptr;
fs::path* CoupledDrainage::dir_ = nullptr;

TEST_F(CoupledDrainage, SaturatedSampleShrinksAsSuctionRises) {
  // While the sample is still saturated, the suction acts as an effective stress pc on the
  // skeleton (the menisci on the top pull it down): elastic compression growing with pc.
  const auto& st = result_->steps;
  ASSERT_EQ(st.size(), settings_->drainage.pc_steps.size());
  std::vector<StepRecord> wet;
  for (const auto& r : st)
    if (r.saturation > 0.95) wet.push_back(r);
  ASSERT_GE(wet.size(), 3u);
  for (std::size_t k = 0; k < wet.size(); ++k) {
    EXPECT_GT(wet[k].strain, 0.0) << "pc " << wet[k].pc;
    if (k > 0) {
      EXPECT_GT(wet[k].strain, wet[k - 1].strain) << "pc " << wet[k].pc;
    }
  }
  // Stiffness of the order of the bonded skeleton's: each saturated increment's modulus
  // Δpc / Δε between 0.02 E and 2 E (an elastic bonded packing gives M ≈ E / 4; the first
  // steps also seat the frictional contacts between the 8 aggregates, softer; the response
  // stiffens as they close, so no proportionality is asserted)
  const double E = settings_->materials[kMatrix].young_Pa;
  double pc_prev = 0.0, e_prev = 0.0;
  for (const auto& r : wet) {
    const double modulus = (r.pc - pc_prev) / (r.strain - e_prev);
    EXPECT_GT(modulus, 0.02 * E) << "pc " << r.pc;
    EXPECT_LT(modulus, 2.0 * E) << "pc " << r.pc;
    pc_prev = r.pc;
    e_prev = r.strain;
  }
  // Air invades once pc passes the entry pressures
  EXPECT_LT(st.back().saturation, 0.6);
}

// At equilibrium the fluid and bridge forces and the weight of the particles are carried by
// the walls: Σ F_ext + Σ m g + Σ wall reactions ≈ 0 (contact forces cancel pairwise).
TEST_F(CoupledDrainage, ExternalForcesBalanceWallReactions) {
  double mass = 0.0;
  for (const double r : packing_->radius) mass += settings_->materials[kMatrix].density_kg_m3 * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const Vec3 weight = mass * settings_->dem.density_scaling * settings_->dem.gravity_m_s2;
  int checked = 0;
  for (const auto& r : result_->steps) {
    if (!r.converged) continue;
    Vec3 reaction = Vec3::Zero();
    double scale = 0.0;
    for (int w = 0; w < 6; ++w) {
      const double sign = w % 2 == 0 ? 1.0 : -1.0;  // min walls push towards +axis
      reaction[w / 2] += sign * r.wall_force[static_cast<std::size_t>(w)];
      scale += r.wall_force[static_cast<std::size_t>(w)];
    }
    if (r.fluid_force.norm() < 1e-12) continue;
    EXPECT_LT((r.fluid_force + weight + reaction).norm(), 0.05 * std::max(scale, r.fluid_force.norm()))
        << "pc " << r.pc << " fluid " << r.fluid_force.transpose() << " walls " << reaction.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 0);
}


// Bonded aggregates under suction: no grain leaves the sample through its free top (with
// fluid forces held constant, a grain losing its contacts between air and water was driven
// out; docs/physics.md §5 improved, see SimulationSettings::fluid_update_displacement).
TEST_F(CoupledDrainage, NoGrainLeavesThroughTheFreeTop) {
  const double r_max = *std::max_element(packing_->radius.begin(), packing_->radius.end());
  for (std::size_t i = 0; i < packing_->size(); ++i)
    EXPECT_LT(result_->final_position[i].z(), packing_->box_hi.z() + r_max) << "particle " << i;
}

// Equilibrium is declared only when both criteria hold: the mean unbalanced-force ratio and
// the largest single-particle ratio (which sees a grain driven by a fluid force without
// support, where the mean does not).
TEST_F(CoupledDrainage, ConvergedStepsMeetBothEquilibriumCriteria) {
  int converged = 0;
  for (const auto& r : result_->steps) {
    EXPECT_GE(r.max_force_ratio, r.unbalanced_ratio) << "pc " << r.pc;  // max ≥ mean
    if (!r.converged) continue;
    ++converged;
    EXPECT_LT(r.unbalanced_ratio, settings_->equilibrium_tolerance) << "pc " << r.pc;
    EXPECT_LT(r.max_force_ratio, settings_->equilibrium_max_force_ratio) << "pc " << r.pc;
  }
  EXPECT_GT(converged, 0);
}

// ---------------------------------------------------------------------------------------
// Fluid forces that follow the grains
// ---------------------------------------------------------------------------------------

// The case that used to blow up (tests/e2e/data/fcc_small.txt, unbonded, soft): after air
// invades at 3 kPa, a grain between air and water pores is pulled towards water above it and
// loses its contacts. With the fluid force held at its first value it kept accelerating out
// through the free top until the DEM stopped on exploding motion (9.6 m/s, step 5672).
// Forces re-evaluated as the grains move bring it to rest in the sample.
SimulationSettings loose_grain_settings() {
  SimulationSettings s;
  s.drainage.pc_steps = {500.0, 1000.0, 3000.0, 6000.0};
  s.equilibrium_max_steps = 3000;
  s.bridges = false;
  s.permeability = s.tortuosity = s.section = false;
  s.materials[kMatrix].young_Pa = 1.0e6;
  return s;
}

TEST(FluidForcesFollowGrains, LooseGrainsNoLongerBlowTheRunUp) {
  const Packing p = load_packing(DRILOS_SOURCE_DIR "/tests/e2e/data/fcc_small.txt");
  const SimulationSettings s = loose_grain_settings();
  ASSERT_GT(s.fluid_update_displacement, 0.0);  // the default
  RunResult r;
  ASSERT_NO_THROW(r = run_drainage(p, s));
  ASSERT_TRUE(r.completed);
  // The lateral walls hold every grain (the top is free: see the fixture test for bonded
  // grains, and docs/coupling.md on the top layers of this soft unbonded packing thrown
  // off when it drains at once)
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 2; ++a) {
      EXPECT_GT(r.final_position[i][a], p.box_lo[a]) << "particle " << i;
      EXPECT_LT(r.final_position[i][a], p.box_hi[a]) << "particle " << i;
    }
  std::int64_t updates = 0;
  for (const auto& st : r.steps) updates += st.network_updates;
  EXPECT_GT(updates, 0);  // the mechanism was exercised
}

TEST(FluidForcesFollowGrains, ZeroDisplacementKeepsTheForcesOfTheStep) {
  const Packing p = load_packing(DRILOS_SOURCE_DIR "/tests/e2e/data/fcc_small.txt");
  SimulationSettings s = loose_grain_settings();
  s.drainage.pc_steps = {500.0, 1000.0};
  s.equilibrium_max_steps = 1000;
  s.fluid_update_displacement = 0.0;  // docs/physics.md §5 / YADE: constant through the equilibration
  const RunResult r = run_drainage(p, s);
  for (const auto& st : r.steps) EXPECT_EQ(st.network_updates, 0) << "pc " << st.pc;
}
TEST(FluidForcesFollowGrains, KeptCellsGiveTheCurveOfFreshTriangulationsWithFewerRebuilds) {
  // The bonded sample of the fixture below drained with every forces update triangulated
  // afresh (fluid_retriangulate_displacement = 0, phases transferred each time) and with the
  // cells kept and moved with the grains (the default): the same strain and saturation
  // curve to within a few per cent of its range, at a fraction of the triangulations.
  const Packing p = small_packing();
  SimulationSettings fresh = coupled_settings();
  fresh.fluid_retriangulate_displacement = 0.0;
  const SimulationSettings kept = coupled_settings();
  ASSERT_GT(kept.fluid_retriangulate_displacement, 0.0);  // the default
  const RunResult a = run_drainage(p, fresh), b = run_drainage(p, kept);
  ASSERT_TRUE(a.completed && b.completed);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  std::int64_t updates_a = 0, rebuilds_a = 0, updates_b = 0, rebuilds_b = 0;
  double range = 0.0;
  for (const auto& st : a.steps) range = std::max(range, std::abs(st.strain));
  ASSERT_GT(range, 1e-4);
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    EXPECT_EQ(a.steps[k].network_rebuilds, a.steps[k].network_updates) << "pc " << a.steps[k].pc;
    EXPECT_LE(b.steps[k].network_rebuilds, b.steps[k].network_updates) << "pc " << b.steps[k].pc;
    updates_a += a.steps[k].network_updates;
    rebuilds_a += a.steps[k].network_rebuilds;
    updates_b += b.steps[k].network_updates;
    rebuilds_b += b.steps[k].network_rebuilds;
    // (measured: strain 4.2 % of the range at most, at 4.4 kPa; saturation 1e-3)
    EXPECT_NEAR(b.steps[k].strain, a.steps[k].strain, 0.08 * range) << "pc " << a.steps[k].pc;
    EXPECT_NEAR(b.steps[k].saturation, a.steps[k].saturation, 0.01) << "pc " << a.steps[k].pc;
  }
  EXPECT_GT(updates_a, 0);
  EXPECT_GT(updates_b, 0);
  EXPECT_LT(rebuilds_b, rebuilds_a / 2);
}

TEST_F(CoupledDrainage, TrappedWaterNeverDrains) { EXPECT_EQ(watch_->violations, 0); }

TEST_F(CoupledDrainage, IsDeterministic) {
  const RunResult again = run_drainage(*packing_, *settings_);
  EXPECT_EQ(again.final_hash, result_->final_hash);
  expect_same_records(again.steps, result_->steps);
}

TEST_F(CoupledDrainage, ThreadCountDoesNotChangeTheResult) {
  for (const int threads : {1, 2}) {
    SimulationSettings t = *settings_;
    t.dem.n_threads = threads;
    EXPECT_EQ(run_drainage(*packing_, t).final_hash, result_->final_hash) << threads << " threads";
  }
}

// Interrupted after 3 steps, resumed from the checkpoint: the same run as without the
// interruption, and the files of the interrupted run already hold the finished steps.
TEST_F(CoupledDrainage, SaveLoadContinueReproducesTheUninterruptedRun) {
  const fs::path dir = temp_dir("coupled_resume");
  RunOptions o = interrupted(dir);
  const RunResult part = run_drainage(*packing_, *settings_, o);
  ASSERT_EQ(part.steps.size(), 3u);
  EXPECT_FALSE(part.completed);
  {
    const auto f = drilos::h5::File::open(dir / "run.h5");
    EXPECT_EQ(f.read<double>("steps/pc").size(), 3u);
    EXPECT_EQ(f.attr_int("/", "completed"), 0);
  }
  o.stop_after = -1;
  o.resume = true;
  const RunResult rest = run_drainage(*packing_, *settings_, o);
  EXPECT_TRUE(rest.completed);
  EXPECT_EQ(rest.final_hash, result_->final_hash);
  expect_same_records(rest.steps, result_->steps);
  // A checkpoint of another packing is refused
  RunOptions other = o;
  other.packing_hash = "another";
  EXPECT_THROW(run_drainage(*packing_, *settings_, other), drilos::Error);
  fs::remove_all(dir);
}

// A checkpoint written before a settings key existed (its settings text lacks the key) is read
// with that key at its default and resumes to the uninterrupted run; a checkpoint whose
// settings differ in a value is refused with the key named.
TEST_F(CoupledDrainage, ACheckpointLackingANewerKeyResumesAndAChangedValueIsRefusedByName) {
  const fs::path dir = temp_dir("coupled_resume_keys");
  RunOptions o = interrupted(dir);
  run_drainage(*packing_, *settings_, o);
  const std::string text = drilos::core::settings_toml(*settings_);
  const auto rewrite = [&](const std::string& from, const std::string& to) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    std::string t = text;
    t.replace(at, from.size(), to);
    drilos::h5::File::open_rw(dir / "checkpoint.h5").set_attr("/", "settings_toml", t);
  };
  o.stop_after = -1;
  o.resume = true;
  const auto line_of = [&](const std::string& key) {
    const std::size_t at = text.find("\n" + key + " = ");
    return at == std::string::npos ? std::string() : text.substr(at + 1, text.find('\n', at + 1) - at);
  };
  // A value changed: refused, naming the key and both values
  const std::string damping = line_of("local_damping");
  ASSERT_FALSE(damping.empty());
  rewrite(damping, "local_damping = 0.25\n");
  try {
    run_drainage(*packing_, *settings_, o);
    ADD_FAILURE() << "a checkpoint with another damping resumed";
  } catch (const drilos::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("[dem] local_damping = 0.25"), std::string::npos) << what;
    EXPECT_NE(what.find("[dem] " + damping.substr(0, damping.size() - 1)), std::string::npos) << what;
  }
  // A key this binary does not know (a newer binary's checkpoint): refused, naming it
  rewrite("[dem]\n", "[dem]\nwarp_drive = true\n");
  try {
    run_drainage(*packing_, *settings_, o);
    ADD_FAILURE() << "a checkpoint with an unknown key resumed";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("[dem] warp_drive = true"), std::string::npos) << e.what();
  }
  // The rattler bound (added in a later version than the checkpoint's writer) left out, at
  // its default in this run: resumed, the same run as without the interruption
  ASSERT_EQ(settings_->fluid_retriangulate_rattler_displacement, SimulationSettings{}.fluid_retriangulate_rattler_displacement);
  const std::string rattler = line_of("fluid_retriangulate_rattler_displacement");
  ASSERT_FALSE(rattler.empty());
  rewrite(rattler, "");
  const RunResult rest = run_drainage(*packing_, *settings_, o);
  EXPECT_TRUE(rest.completed);
  EXPECT_EQ(rest.final_hash, result_->final_hash);
  fs::remove_all(dir);
}

TEST_F(CoupledDrainage, RunFileHasUnitsAndProvenance) {
  const auto f = drilos::h5::File::open(*dir_ / "run.h5");
  EXPECT_EQ(f.attr_string("steps/pc", "unit"), "Pa");
  EXPECT_EQ(f.attr_string("steps/crack_area_cum", "unit"), "m2");
  EXPECT_EQ(f.attr_string("/", "packing_hash"), "test");
  EXPECT_EQ(f.attr_int("/", "completed"), 1);
  EXPECT_EQ(f.attr_int("/", "seed"), 7);
  const auto sw = f.read<double>("steps/saturation");
  ASSERT_EQ(sw.size(), result_->steps.size());
  EXPECT_EQ(sw.back(), result_->steps.back().saturation);
  const auto classes = f.read<std::int64_t>("run/throat_class_count");
  EXPECT_EQ(classes.size(), 4u);
  EXPECT_GT(std::accumulate(classes.begin(), classes.end(), std::int64_t{0}), 0);
  // curve.csv: a header naming units, one line per step
  std::ifstream csv(*dir_ / "curve.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("pc [Pa],saturation [1],strain [1]", 0), 0u) << header;
  std::size_t lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, result_->steps.size());
}

// ---------------------------------------------------------------------------------------
// Bad input
// ---------------------------------------------------------------------------------------

TEST(RunDrainage, EmptyPackingIsAnError) {
  Packing p;
  p.box_hi = Vec3(1e-3, 1e-3, 1e-3);
  try {
    const SimulationSettings s;
    run_drainage(p, s);
    FAIL() << "no error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty packing"), std::string::npos) << e.what();
  }
}

TEST(RunDrainage, NonIncreasingPressuresAreAnError) {
  SimulationSettings s;
  s.rigid = true;
  s.drainage.pc_steps = {100.0, 100.0};
  EXPECT_THROW(run_drainage(small_packing(), s), drilos::Error);
}

TEST(RunDrainage, NoReservoirFaceIsAnError) {
  SimulationSettings s;
  s.rigid = true;
  s.drainage.air_faces = 0;
  EXPECT_THROW(run_drainage(small_packing(), s), drilos::Error);
}

}  // namespace

// The soft end of the range finding's limits (particles 1e5 Pa, bonds 10 Pa): large strains
// and most bonds broken, and still every pressure step to 10 kPa, finite and in the box.
TEST(SoftEnd, SoftestParticlesAndWeakestBondsRunToTheLastStep) {
  const Packing p = small_packing();
  SimulationSettings s = coupled_settings();
  s.drainage.pc_steps = DrainageSettings::default_pc_steps(1000.0, 10000.0, 1000.0);
  s.materials[kMatrix].young_Pa = 1e5;
  s.materials[kMatrix].bond_strength_Pa = 10.0;
  s.equilibrium_max_steps = 2000;
  s.lateral = LateralBoundary::kMembrane;
  const RunResult r = run_drainage(p, s);
  ASSERT_TRUE(r.completed);
  ASSERT_EQ(r.steps.size(), s.drainage.pc_steps.size());
  double strain_max = 0.0;
  for (const auto& st : r.steps) {
    EXPECT_TRUE(std::isfinite(st.strain)) << "pc " << st.pc;
    EXPECT_TRUE(std::isfinite(st.saturation)) << "pc " << st.pc;
    strain_max = std::max(strain_max, st.strain);
  }
  EXPECT_GT(strain_max, 0.01);  // a soft sample: percent strains
  std::int64_t cracks = 0;
  for (auto n : r.steps.back().cracks_cum) cracks += n;
  EXPECT_GT(cracks, static_cast<std::int64_t>(p.bonds.size()) / 4) << "of " << p.bonds.size() << " bonds";
  const double r_max = *std::max_element(p.radius.begin(), p.radius.end());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_TRUE(r.final_position[i].allFinite()) << i;
    EXPECT_LT(r.final_position[i].z(), p.box_hi.z() + 2 * r_max) << "particle " << i;
  }
}
