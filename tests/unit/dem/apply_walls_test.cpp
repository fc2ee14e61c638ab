// Walls (contact_forces.cpp wall contacts, apply_walls.cpp kinematics and servo).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../../support/dem_scenes.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

TEST(Walls, SphereRestsOnBottomWallAtWeightOverStiffness) {
  // A sphere under gravity settles on the fixed bottom wall with penetration m g / (E R)
  const double r = 1e-3, e = 1e6;
  Packing p;
  p.position = {Vec3(0.5e-2, 0.5e-2, r * 1.5)};
  p.radius = {r};
  p.material = {0};
  p.box_lo = Vec3::Zero();
  p.box_hi = Vec3::Constant(1e-2);
  MaterialParams m;
  m.young_Pa = e;
  DemSettings set;
  set.gravity_m_s2 = Vec3(0, 0, -9.81);
  set.n_threads = 1;
  const Model model = make_model(p, {m}, set);
  State s = make_state(model, p);
  EXPECT_EQ(s.walls[4].mode, WallMode::kFixed) << "bottom fixed by default";
  EXPECT_EQ(s.walls[5].mode, WallMode::kOff) << "top free by default";
  const EquilibriumReport rep = equilibrate(model, s, {.tolerance = 1e-6, .max_steps = 200000});
  EXPECT_TRUE(rep.converged) << rep.ratio;
  const double weight = model.mass[0] * 9.81;
  const double pen = r - s.position[0].z();
  EXPECT_NEAR(pen / (weight / (e * r)), 1.0, 1e-4);
  EXPECT_NEAR(s.walls[4].force_N / weight, 1.0, 1e-4) << "the wall force measures the weight";
  EXPECT_EQ(s.walls[4].n_contacts, 1);
}

TEST(Walls, LateralWallsAreFrictionless) {
  // A sphere pressed against the xmin wall and sliding along it keeps its tangential speed
  Packing p;
  p.position = {Vec3(0.9e-3, 5e-3, 5e-3)};
  p.radius = {1e-3};
  p.material = {0};
  p.box_lo = Vec3::Zero();
  p.box_hi = Vec3::Constant(1e-2);
  DemSettings set;
  set.local_damping = 0.0;
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  s.velocity[0] = Vec3(0, 0.01, 0);
  steps(model, s, 100);
  EXPECT_EQ(s.velocity[0].y(), 0.01);
  EXPECT_EQ(s.angular_velocity[0].norm(), 0.0);
}

TEST(Walls, StressControlledTopWallReachesItsTargetOnAPacking) {
  // A bonded packing between the fixed bottom and a servo-controlled top wall: the measured
  // stress F / A on the top wall reaches the target, and the bottom wall carries the same
  test::BondedPackingSpec spec;
  spec.n_particles = 500;
  const Packing p = test::bonded_lattice_packing(spec);
  MaterialParams m;
  m.bond_strength_Pa = 1e9;
  DemSettings set;
  set.n_threads = 1;
  set.wall_max_speed_ratio = 1e-3;
  const Model model = make_model(p, {m}, set);
  State s = make_state(model, p);
  // top wall just above the highest sphere, stress-controlled
  double top = 0.0;
  for (std::size_t q = 0; q < model.n_particles; ++q) top = std::max(top, s.position[q].z() + model.radius[q]);
  s.walls[5].mode = WallMode::kStress;
  s.walls[5].position_m = top + 0.05 * model.mean_radius;
  const double area = (p.box_hi.x() - p.box_lo.x()) * (p.box_hi.y() - p.box_lo.y());
  const double target = 2000.0;  // [Pa]
  s.walls[5].target_stress_Pa = target;
  double stress = 0.0;
  for (int round = 0; round < 100; ++round) {
    steps(model, s, 500);
    stress = s.walls[5].force_N / area;
    if (std::abs(stress / target - 1.0) < 1e-3 && unbalanced_force_ratio(model, s) < 0.01) break;
  }
  EXPECT_NEAR(stress / target, 1.0, 0.01);
  EXPECT_NEAR(s.walls[4].force_N / area / target, 1.0, 0.02) << "bottom carries the same load";
  EXPECT_LT(s.walls[5].position_m, top) << "the wall moved down into the packing";
}

TEST(Walls, VelocityWallMovesAtItsSpeed) {
  Packing p = test::two_spheres(1e-3, 1e-3, 3e-3);
  DemSettings set;
  set.fixed_dt_s = 1e-6;
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  const double x0 = s.walls[1].position_m;
  s.walls[1].mode = WallMode::kVelocity;
  s.walls[1].velocity_m_s = -0.1;
  steps(model, s, 1000);
  EXPECT_NEAR(s.walls[1].position_m, x0 - 0.1 * 1e-3, 1e-12);
}
