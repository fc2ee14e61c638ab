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

// A centre sphere and four neighbours at the tetrahedron's directions, each overlapping it by
// 1 % of the radius, no walls. Three touching neighbours and no bond: a rattler (a sphere is
// held in 3D by four contacts); all four: not; three and a bond to a fourth that does not
// touch: not (it is held by its bond); the floor counts as a contact.
TEST(Rattler, NoBondAndFewerThanFourContactsMakeARattler) {
  const double r = 1e-4, d = 2.0 * r * 0.99;
  const Vec3 dirs[4] = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  auto scene = [&](int touching, bool bond_to_far) {
    Packing p;
    p.position = {Vec3(0, 0, 0)};
    for (int k = 0; k < 4; ++k) p.position.push_back((k < touching ? d : 2.5 * r) * dirs[k].normalized());
    p.radius.assign(5, r);
    p.material.assign(5, kMatrix);
    p.aggregate.assign(5, -1);
    if (bond_to_far) p.bonds.push_back({0, 4, 1.0});
    p.box_lo = Vec3::Constant(-1e-2);
    p.box_hi = Vec3::Constant(1e-2);
    return p;
  };
  DemSettings set;
  set.gravity_m_s2 = Vec3::Zero();
  set.n_threads = 1;
  auto rattler = [&](const Packing& p, bool floor) {
    const Model model = make_model(p, {MaterialParams{}}, set);
    State s = make_state(model, p);
    test::walls_off(s);
    if (floor) {
      s.walls[4].mode = WallMode::kFixed;
      s.walls[4].position_m = -0.995 * r;  // the centre sphere touches it
    }
    update_neighbours(model, s, true);
    contact_forces(model, s);
    return is_rattler(model, s, 0);
  };
  EXPECT_TRUE(rattler(scene(3, false), false));
  EXPECT_FALSE(rattler(scene(4, false), false));
  EXPECT_FALSE(rattler(scene(3, true), false));
  EXPECT_TRUE(rattler(scene(2, false), false));
  EXPECT_FALSE(rattler(scene(3, false), true));
  EXPECT_TRUE(rattler(scene(2, false), true));
}
