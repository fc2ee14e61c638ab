// Time integration (core/src/dem/integrate.cpp, step.cpp): energy conservation of an
// undamped bonded cluster, free flight, gravity, health checks.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../../support/dem_scenes.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

TEST(Integrate, UndampedBondedClusterConservesTotalEnergyOver1e4Steps) {
  test::BondedPackingSpec spec;
  spec.n_particles = 300;
  spec.seed = 3;
  const Packing p = test::bonded_lattice_packing(spec);
  MaterialParams m;
  m.young_Pa = 1e7;
  m.bond_strength_Pa = 1e12;  // elastic: nothing breaks, nothing slides
  DemSettings set;
  set.local_damping = 0.0;
  set.n_threads = 1;
  const Model model = make_model(p, {m}, set);
  State s = make_state(model, p);
  test::walls_off(s);
  // Random velocities: the cluster vibrates, translates and spins
  Rng rng(11);
  for (std::size_t q = 0; q < model.n_particles; ++q) {
    s.velocity[q] = 1e-3 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    s.angular_velocity[q] = 10.0 * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  step(model, s);
  const double e0 = energies(model, s).total();
  double max_dev = 0.0, min_elastic = 1e300, max_elastic = 0.0;
  for (int k = 0; k < 10000; ++k) {
    step(model, s);
    if (k % 50 == 0) {
      const Energies e = energies(model, s);
      max_dev = std::max(max_dev, std::abs(e.total() - e0) / e0);
      min_elastic = std::min(min_elastic, e.elastic_normal + e.elastic_shear);
      max_elastic = std::max(max_elastic, e.elastic_normal + e.elastic_shear);
    }
  }
  EXPECT_EQ(n_intact_bonds(s), model.n_bonds());
  EXPECT_GT(max_elastic, 0.05 * e0) << "the test must exchange kinetic and elastic energy";
  EXPECT_LT(max_dev, 0.005) << "relative drift of the total energy";
}

TEST(Integrate, FreeSphereFallsWithGravity) {
  // x(t) = x0 + ½ g t²: leapfrog is exact for a constant force (with v(−dt/2) = −g dt/2)
  Packing p = test::two_spheres(1e-3, 1e-3, 1.0);
  DemSettings set;
  set.gravity_m_s2 = Vec3(0, 0, -9.81);
  set.fixed_dt_s = 1e-4;
  set.local_damping = 0.0;  // Cundall damping would also brake a free fall
  set.n_threads = 1;
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  test::walls_off(s);
  for (auto& v : s.velocity) v = -0.5 * set.fixed_dt_s * set.gravity_m_s2;
  steps(model, s, 1000);
  const double t = s.time_s;
  EXPECT_NEAR(t, 0.1, 1e-12);
  EXPECT_NEAR(s.position[0].z(), -0.5 * 9.81 * t * t, 1e-9);
  EXPECT_NEAR(s.position[1].x(), 1.0, 1e-15);
}

TEST(Integrate, DensityScalingScalesMassButNotWeight) {
  Packing p = test::two_spheres(1e-3, 1e-3, 1.0);
  DemSettings set;
  set.gravity_m_s2 = Vec3(0, 0, -9.81);
  set.density_scaling = 100.0;
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  test::walls_off(s);
  contact_forces(model, s);
  EXPECT_NEAR(model.mass[0], 100.0 * 2640.0 * 4.0 / 3.0 * std::numbers::pi * 1e-9, 1e-15);
  EXPECT_NEAR(s.force[0].z(), -9.81 * model.mass[0] / 100.0, 1e-15);
}

TEST(Integrate, ExplodingMotionIsReportedWithStepStageAndParticle) {
  Packing p = test::two_spheres(1e-3, 1e-3, 1.0);
  DemSettings set;
  set.fixed_dt_s = 1e-3;
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  test::walls_off(s);
  s.velocity[1] = Vec3(0, 10.0, 0);  // 1 cm per step for a 1 mm sphere
  try {
    step(model, s);
    FAIL() << "expected drilos::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("step 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("integrate"), std::string::npos) << msg;
    EXPECT_NE(msg.find("particle 1"), std::string::npos) << msg;
  }
}

TEST(Integrate, NonFiniteExternalForceIsReportedByContactForces) {
  Packing p = test::two_spheres(1e-3, 1e-3, 1.0);
  const Model model = make_model(p, {MaterialParams{}}, {});
  State s = make_state(model, p);
  s.external_force[1] = Vec3(std::nan(""), 0, 0);
  try {
    step(model, s);
    FAIL() << "expected drilos::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("contact_forces"), std::string::npos) << msg;
    EXPECT_NE(msg.find("particle 1"), std::string::npos) << msg;
  }
}
