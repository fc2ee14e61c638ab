// Equilibrium diagnostics (diagnostics.cpp): the mean and the largest unbalanced-force
// ratios on a hand-worked two-sphere case.
#include <gtest/gtest.h>

#include "../../support/dem_scenes.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

// Two unbonded spheres overlapping by δ on the x axis, sphere 0 pushed towards sphere 1 by
// an external force f = 4 kn δ, no gravity, no walls. One force evaluation gives the
// contact force kn δ (mean contact force kn δ), resultants |f − kn δ| = 3 kn δ on sphere 0
// and kn δ on sphere 1: mean ratio (3 + 1) / 2 = 2, largest ratio 3.
TEST(UnbalancedForce, MeanAndLargestRatiosOfTwoPressedSpheres) {
  const double r = 1e-4, overlap = 1e-7;
  const Packing p = test::two_spheres(r, r, 2.0 * r - overlap);
  DemSettings set;
  set.gravity_m_s2 = Vec3::Zero();
  set.n_threads = 1;
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  test::walls_off(s);
  update_neighbours(model, s, true);
  contact_forces(model, s);  // kn is known once the contact exists
  ASSERT_EQ(s.contacts.size(), 1u);
  const double kn = s.contacts.kn[0];
  ASSERT_GT(kn, 0.0);
  s.external_force[0] = Vec3(4.0 * kn * overlap, 0.0, 0.0);
  contact_forces(model, s);
  EXPECT_NEAR(s.contacts.force[0].norm() / (kn * overlap), 1.0, 1e-9);
  EXPECT_NEAR(unbalanced_force_ratio(model, s), 2.0, 1e-9);
  EXPECT_NEAR(max_unbalanced_force_ratio(model, s), 3.0, 1e-9);
}

// A grain with an external force and no contact while the rest of the packing is at rest:
// the mean hides it as n grows, the largest ratio does not.
TEST(UnbalancedForce, LargestRatioSeesOneDrivenGrainThatTheMeanHides) {
  test::BondedPackingSpec spec;
  spec.n_particles = 400;
  const Packing p = test::bonded_lattice_packing(spec);
  DemSettings set;
  set.n_threads = 1;
  const Model model = make_model(p, {MaterialParams{}}, set);
  State s = make_state(model, p);
  for (auto& f : s.external_force) f = Vec3(0, 0, -1e-6);
  const EquilibriumReport eq = equilibrate(model, s, {.tolerance = 0.01, .check_interval = 50});
  ASSERT_TRUE(eq.converged);
  // Mean contact force F̄ from the converged state; one grain now gets an extra 2 F̄
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < s.contacts.size(); ++k)
    if (s.contacts.flags[k] & kTouching) sum += s.contacts.force[k].norm(), ++n;
  for (const Wall& w : s.walls)
    if (w.mode != WallMode::kOff) sum += w.force_N, n += static_cast<std::size_t>(w.n_contacts);
  const double mean_contact = sum / static_cast<double>(n);
  s.external_force[7] += Vec3(2.0 * mean_contact, 0.0, 0.0);
  contact_forces(model, s);
  EXPECT_LT(unbalanced_force_ratio(model, s), 0.02);  // 2 F̄ / 400 on top of < 0.01
  EXPECT_GT(max_unbalanced_force_ratio(model, s), 1.9);
}
