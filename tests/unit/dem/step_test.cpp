// The step loop and quasi-static equilibration (step.cpp, diagnostics.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "../../support/dem_scenes.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

namespace {
struct Scene {
  Packing packing;
  Model model;
  State state;
};
Scene loaded_packing(double external_N) {
  Scene sc;
  test::BondedPackingSpec spec;
  spec.n_particles = 400;
  sc.packing = test::bonded_lattice_packing(spec);
  MaterialParams m;
  m.bond_strength_Pa = 1e9;
  DemSettings set;
  set.n_threads = 1;
  sc.model = make_model(sc.packing, {m}, set);
  sc.state = make_state(sc.model, sc.packing);
  // a constant downward external force on every particle (as the fluid coupling sets it)
  for (auto& f : sc.state.external_force) f = Vec3(0, 0, -external_N);
  return sc;
}
}  // namespace

TEST(Equilibrate, ExternalForcesComeToEquilibriumBelowTheTolerance) {
  Scene sc = loaded_packing(1e-6);
  const EquilibriumReport r = equilibrate(sc.model, sc.state, {.tolerance = 0.01, .check_interval = 50});
  EXPECT_TRUE(r.converged);
  EXPECT_LT(r.ratio, 0.01);
  EXPECT_EQ(r.steps % 50, 0);
  EXPECT_NEAR(r.ratio, unbalanced_force_ratio(sc.model, sc.state), 0.0);
  // the bottom wall carries the whole external load (within the unbalanced part)
  const double load = 1e-6 * static_cast<double>(sc.model.n_particles);
  EXPECT_NEAR(sc.state.walls[4].force_N / load, 1.0, 0.02);
}

TEST(Equilibrate, StepCapIsReported) {
  Scene sc = loaded_packing(1e-6);
  const EquilibriumReport r = equilibrate(sc.model, sc.state, {.tolerance = 1e-12, .max_steps = 300});
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.steps, 300);
  EXPECT_EQ(sc.state.step, 300);
  EXPECT_GT(r.ratio, 1e-12);
}

TEST(Step, NeighbourListIsRebuiltOnlyAfterHalfSkinMotion) {
  // Uniform drift v: every particle moves alike, so the two largest displacements pass the
  // skin, and the list is rebuilt, every time the drift passes skin / 2
  Scene sc = loaded_packing(0.0);
  test::walls_off(sc.state);
  const double dt = sc.state.dt_s;
  const double skin = sc.model.verlet_skin;
  const int n_steps = 1000;
  const double v = 3.2 * skin / (n_steps * dt);  // 3.2 skins → 6 rebuilds (each after > skin / 2)
  for (auto& x : sc.state.velocity) x = Vec3(v, 0, 0);
  const auto r0 = sc.state.n_neighbour_rebuilds;
  steps(sc.model, sc.state, n_steps);
  EXPECT_EQ(sc.state.n_neighbour_rebuilds - r0, 6);
}

namespace {
// Rebuild count and the displacement of sphere 0 at the first rebuild, for two spheres of
// radius R whose gap is 1.5 skins, sphere 0 moving towards sphere 1 at v0 and sphere 1 at
// v1 (undamped, free space), stepped until they have separated again.
struct Approach {
  std::int64_t rebuilds_before_contact = 0;
  double first_rebuild_displacement = -1.0;  // [m] of sphere 0
  double skin = 0.0, step_length = 0.0;      // [m]
  Vec3 v_after[2];
};
Approach approach(double v0_in_skins, double v1_in_skins) {
  const double r = 1e-3;
  DemSettings set;
  set.n_threads = 1;
  set.local_damping = 0.0;
  set.dt_safety = 0.02;  // ~100 steps per contact: restitution 1 to well within 1 %
  Packing p0 = test::two_spheres(r, r, 2.0 * r);  // for the skin and time step only
  const double skin = make_model(p0, {MaterialParams{}}, set).verlet_skin;
  Packing p = test::two_spheres(r, r, 2.0 * r + 1.5 * skin);
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  test::walls_off(s);
  const double v_unit = skin / (400.37 * s.dt_s);  // a skin in ~400 steps (no step ends on it)
  s.velocity[0] = Vec3(v0_in_skins * v_unit, 0, 0);
  s.velocity[1] = Vec3(-v1_in_skins * v_unit, 0, 0);
  Approach a;
  a.skin = skin;
  a.step_length = std::max(v0_in_skins, v1_in_skins) * v_unit * s.dt_s;
  const Vec3 x0 = s.position[0];
  const std::int64_t r0 = s.n_neighbour_rebuilds;
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    step(model, s);
    const double gap = (s.position[1] - s.position[0]).norm() - 2.0 * r;
    if (!touched && s.n_neighbour_rebuilds > r0 && a.first_rebuild_displacement < 0.0)
      a.first_rebuild_displacement = (s.reference_position[0] - x0).norm();
    if (gap < 0.0) touched = true;
    if (!touched) a.rebuilds_before_contact = s.n_neighbour_rebuilds - r0;
    if (touched && gap > 0.5 * skin) break;
  }
  a.v_after[0] = s.velocity[0] / v_unit;
  a.v_after[1] = s.velocity[1] / v_unit;
  return a;
}
}  // namespace

TEST(Step, OneMovingSphereTravelsAWholeSkinBeforeARebuildAndMissesNoContact) {
  // Only sphere 0 moves: the list is valid until it has moved a whole skin (the gap of any
  // unlisted pair was > skin), then the rebuild lists the pair before they touch
  const Approach one = approach(1.0, 0.0);
  EXPECT_EQ(one.rebuilds_before_contact, 1);  // (the skin / 2 rule: 2, at 0.5 and 1 skin)
  EXPECT_GT(one.first_rebuild_displacement, one.skin);
  EXPECT_LE(one.first_rebuild_displacement, one.skin + 1.01 * one.step_length);
  // the collision happened: undamped equal spheres exchange their velocities
  EXPECT_NEAR(one.v_after[0].x(), 0.0, 0.01);
  EXPECT_NEAR(one.v_after[1].x(), 1.0, 0.01);
}

TEST(Step, TwoApproachingSpheresRebuildAfterHalfASkinEach) {
  // Both move: their gap closes by the sum of the displacements, so the rebuild comes when
  // each has moved half a skin
  const Approach two = approach(1.0, 1.0);
  EXPECT_GE(two.rebuilds_before_contact, 1);
  EXPECT_GT(two.first_rebuild_displacement, 0.5 * two.skin);
  EXPECT_LE(two.first_rebuild_displacement, 0.5 * two.skin + 1.01 * two.step_length);
  EXPECT_NEAR(two.v_after[0].x(), -1.0, 0.01);
  EXPECT_NEAR(two.v_after[1].x(), 1.0, 0.01);
}

// Per-particle density scaling (DemSettings::match_matrix_time_step): a coating 1000× stiffer
// than the matrix no longer sets the time step; the weights stay those of the true masses, so
// the floor carries the same load at equilibrium, reached in far fewer steps.
TEST(DensityScaling, AStiffCoatingTakesTheMatrixTimeStepAndTheFloorCarriesTheSameWeight) {
  test::BondedPackingSpec spec;
  spec.n_particles = 400;
  Packing p = test::bonded_lattice_packing(spec);
  const double z_min = std::min_element(p.position.begin(), p.position.end(),
                                        [](const Vec3& a, const Vec3& b) { return a.z() < b.z(); })->z();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.position[i].z() < z_min + spec.radius_m) p.material[i] = kCoating;  // the bottom layer
  MaterialParams matrix, coating;
  matrix.young_Pa = 1e6;
  matrix.bond_strength_Pa = coating.bond_strength_Pa = 1e9;
  coating.young_Pa = 1e9;
  DemSettings set;
  set.n_threads = 1;
  set.gravity_m_s2 = Vec3(0, 0, -1e4);  // a heavy fictitious gravity: the weights dominate the load
  const Model plain = make_model(p, {matrix, coating}, set);
  set.match_matrix_time_step = true;
  const Model matched = make_model(p, {matrix, coating}, set);
  double target = std::numeric_limits<double>::infinity(), weight = 0.0;
  std::size_t n_coating = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.material[i] == kMatrix) target = std::min(target, plain.mass[i] / (matrix.young_Pa * p.radius[i]));
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_EQ(matched.weight_mass[i], plain.mass[i]) << i;
    weight += 1e4 * plain.mass[i];
    if (p.material[i] == kMatrix) {
      EXPECT_EQ(matched.mass[i], plain.mass[i]) << i;
    } else {
      ++n_coating;
      EXPECT_NEAR(matched.mass[i] / (coating.young_Pa * p.radius[i]) / target, 1.0, 1e-12) << i;
      EXPECT_NEAR(matched.inertia[i] / matched.mass[i], plain.inertia[i] / plain.mass[i], 1e-20) << i;
    }
  }
  ASSERT_GT(n_coating, 20u);
  State a = make_state(plain, p), b = make_state(matched, p);
  EXPECT_GT(b.dt_s, 5.0 * a.dt_s);  // √1000 ≈ 32 for lone contacts; the matrix–coating pairs cut it
  const EquilibriumSettings eq{.tolerance = 0.01, .check_interval = 50, .max_steps = 200000};
  const EquilibriumReport ra = equilibrate(plain, a, eq), rb = equilibrate(matched, b, eq);
  ASSERT_TRUE(ra.converged);
  ASSERT_TRUE(rb.converged);
  EXPECT_NEAR(a.walls[4].force_N / weight, 1.0, 0.02);
  EXPECT_NEAR(b.walls[4].force_N / weight, 1.0, 0.02);
  EXPECT_LT(rb.steps * 2, ra.steps) << "matched " << rb.steps << " steps, plain " << ra.steps;
}

// A grain whose speed carries it more than max_step_displacement_ratio × R in one step stops
// the steps with the DEM's health error (the type the sweep answers with a smaller step),
// naming the particle; one at a tenth of that speed steps on.
TEST(StepHealth, ARunawayGrainStopsTheStepsWithTheHealthErrorNamingIt) {
  for (const double fraction : {2.0, 0.1}) {
    Scene sc = loaded_packing(0.0);
    const std::size_t p = 17;
    const double bound = sc.model.settings.max_step_displacement_ratio * sc.model.radius[p];
    sc.state.velocity[p] = Vec3(0, 0, fraction * bound / sc.state.dt_s);
    if (fraction > 1.0) {
      try {
        steps(sc.model, sc.state, 1);
        ADD_FAILURE() << "no error for a grain moving " << fraction << " × the bound in one step";
      } catch (const DemHealthError& e) {
        EXPECT_NE(std::string(e.what()).find("particle 17"), std::string::npos) << e.what();
      }
    } else {
      EXPECT_NO_THROW(steps(sc.model, sc.state, 1));
    }
  }
}
