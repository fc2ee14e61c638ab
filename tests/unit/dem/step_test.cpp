// The step loop and quasi-static equilibration (step.cpp, diagnostics.cpp).
#include <gtest/gtest.h>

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
  // Uniform drift v: a rebuild every time the drift exceeds skin / 2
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
