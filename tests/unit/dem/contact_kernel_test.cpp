// The batched contact kernel (core/src/dem/contact_forces.cpp: 4 contacts per AVX2 batch in
// the common state, the scalar law otherwise) against an independent per-contact evaluation
// of the JCFpm law written here from first principles (torques as r × F), on a moving
// polydisperse packing with bonded and frictional contacts; and the AVX2 path against the
// scalar law, bit for bit (detail::use_scalar_contact_law_only, contact_kernel.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <string>
#include <utility>

#include "../../support/dem_scenes.hpp"
#include "drilos/base/random.hpp"
#include "dem/contact_kernel.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

namespace {

struct Expected {
  Vec3 force = Vec3::Zero(), torque_j = Vec3::Zero(), torque_i = Vec3::Zero(), shear = Vec3::Zero();
  bool touching = false;
};

// The law for contact k of state s (before the evaluation), no bond break expected.
Expected reference_contact(const Model& m, const State& s, std::size_t k) {
  const Contacts& c = s.contacts;
  const auto i = static_cast<std::size_t>(c.i[k]), j = static_cast<std::size_t>(c.j[k]);
  Expected e;
  const Vec3 d = s.position[j] - s.position[i];
  const double dist = d.norm();
  const Vec3 n = d / dist;
  const double pen = m.radius[i] + m.radius[j] - dist;
  const double big_d = pen - c.rest_penetration[k];
  const bool bonded = c.flags[k] & kBonded;
  if (!bonded && (pen <= 0.0 || big_d < 0.0)) return e;  // apart
  e.touching = true;
  const double fn = c.kn[k] * big_d;
  // History: projected on the new tangent plane with its magnitude kept, turned about n
  // by the mean spin over the step (first order in θ)
  Vec3 fs = Vec3::Zero();
  if ((c.flags[k] & kTouching) && c.shear_force[k].norm() > 0.0) {
    const Vec3 old = c.shear_force[k];
    const Vec3 t = old - old.dot(n) * n;
    fs = t * (old.norm() / t.norm());
    const double theta = 0.5 * s.dt_s * n.dot(s.angular_velocity[i] + s.angular_velocity[j]);
    fs += theta * n.cross(fs);
  }
  // Tangential relative velocity of the contact points (arms R − δ/2)
  const double arm_i = m.radius[i] - 0.5 * pen, arm_j = m.radius[j] - 0.5 * pen;
  const Vec3 vc_i = s.velocity[i] + s.angular_velocity[i].cross(arm_i * n);
  const Vec3 vc_j = s.velocity[j] + s.angular_velocity[j].cross(-arm_j * n);
  const Vec3 vr = vc_j - vc_i;
  fs -= c.ks[k] * s.dt_s * (vr - vr.dot(n) * n);
  // Coulomb cap of a frictional contact
  if (!bonded) {
    const double phi = std::min(m.materials[static_cast<std::size_t>(m.material[i])].friction_deg,
                                m.materials[static_cast<std::size_t>(m.material[j])].friction_deg);
    const double cap = fn * std::tan(phi * std::numbers::pi / 180.0);
    if (fs.norm() > cap) fs *= cap / fs.norm();
  }
  e.shear = fs;
  e.force = fn * n + fs;
  e.torque_j = (-arm_j * n).cross(e.force);
  e.torque_i = (arm_i * n).cross(-e.force);
  return e;
}

struct Moving {
  Model model;
  State state;
};

// (two_materials: every other particle of a second material with a smaller friction angle)
Moving moving_packing(int threads, bool two_materials = false) {
  test::BondedPackingSpec spec;
  spec.n_particles = 700;
  spec.seed = 5;
  Packing p = test::bonded_lattice_packing(spec);
  // Every third bond removed: those pairs are frictional contacts where they overlap
  std::vector<PackingBond> kept;
  for (std::size_t b = 0; b < p.bonds.size(); ++b)
    if (b % 3 != 0) kept.push_back(p.bonds[b]);
  p.bonds = kept;
  // Compressed by 5 % about the centre (radii are R (1 − 0.1 u)): neighbours overlap, unbonded ones push
  Vec3 centre = Vec3::Zero();
  for (const Vec3& x : p.position) centre += x / static_cast<double>(p.position.size());
  for (Vec3& x : p.position) x = centre + 0.95 * (x - centre);
  MaterialParams mat;
  mat.young_Pa = 6.7e6;
  mat.bond_strength_Pa = 1e9;  // no break
  MaterialParams soft = mat;
  soft.friction_deg = 18.0;
  std::vector<MaterialParams> mats{mat};
  if (two_materials) {
    for (std::size_t q = 0; q < p.material.size(); ++q) p.material[q] = (q % 2 == 0) ? kMatrix : kCoating;
    mats.push_back(soft);
  }
  DemSettings set;
  set.n_threads = threads;
  Moving mv{make_model(p, mats, set), {}};
  mv.state = make_state(mv.model, p);
  test::walls_off(mv.state);
  Rng rng(11);
  const double speed = 1e-3;  // [m s^-1]
  for (std::size_t q = 0; q < mv.model.n_particles; ++q) {
    mv.state.velocity[q] = speed * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    mv.state.angular_velocity[q] =
        speed / mv.model.radius[q] * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  steps(mv.model, mv.state, 40);  // shear history builds up
  return mv;
}

}  // namespace

TEST(ContactKernel, EveryContactMatchesAnIndependentEvaluationOfTheLaw) {
  for (bool two_materials : {false, true}) {
    SCOPED_TRACE(two_materials ? "two materials" : "one material");
    Moving mv = moving_packing(1, two_materials);
    const State before = mv.state;
    contact_forces(mv.model, mv.state);
    const Contacts& c = mv.state.contacts;
    ASSERT_EQ(c.size(), before.contacts.size());
    double fmax = 0.0, tmax = 0.0;
    std::vector<Expected> ref(c.size());
    for (std::size_t k = 0; k < c.size(); ++k) {
      ref[k] = reference_contact(mv.model, before, k);
      fmax = std::max(fmax, ref[k].force.norm());
      tmax = std::max(tmax, ref[k].torque_j.norm());
    }
    ASSERT_GT(fmax, 0.0);
    std::size_t n_bonded = 0, n_frictional = 0, n_sheared = 0;
    for (std::size_t k = 0; k < c.size(); ++k) {
      const bool touching = c.flags[k] & kTouching;
      ASSERT_EQ(touching, ref[k].touching) << "contact " << k;
      if (!touching) continue;
      ((c.flags[k] & kBonded) ? n_bonded : n_frictional) += 1;
      if (ref[k].shear.norm() > 1e-3 * fmax) ++n_sheared;
      EXPECT_LT((c.force[k] - ref[k].force).norm(), 1e-10 * fmax) << "contact " << k;
      EXPECT_LT((c.shear_force[k] - ref[k].shear).norm(), 1e-10 * fmax) << "contact " << k;
      EXPECT_LT((c.torque_j[k] - ref[k].torque_j).norm(), 1e-10 * tmax) << "contact " << k;
    }
    // The scene exercises both kinds of contact, with shear history, in hundreds of batches
    EXPECT_GT(n_bonded, 1500u);
    EXPECT_GT(n_frictional, 100u);
    EXPECT_GT(n_sheared, 1000u);
    // Resultants: Σ over contacts of the forces on j and the reactions on i (r × F torques)
    std::vector<Vec3> f(mv.model.n_particles, Vec3::Zero()), t(mv.model.n_particles, Vec3::Zero());
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (!ref[k].touching) continue;
      const auto i = static_cast<std::size_t>(c.i[k]), j = static_cast<std::size_t>(c.j[k]);
      f[j] += ref[k].force;
      f[i] -= ref[k].force;
      t[j] += ref[k].torque_j;
      t[i] += ref[k].torque_i;
    }
    for (std::size_t p = 0; p < mv.model.n_particles; ++p) {
      EXPECT_LT((mv.state.force[p] - f[p]).norm(), 1e-10 * fmax) << "particle " << p;
      EXPECT_LT((mv.state.torque[p] - t[p]).norm(), 1e-10 * tmax) << "particle " << p;
    }
  }
}

TEST(ContactKernel, FusedStepsEqualTheStagesCalledOneByOne) {
  // steps() runs contact_forces and integrate in one parallel region; the same law called
  // stage by stage must give the same motion (up to rounding of fused multiply-adds)
  // (1 thread: one sweep over the blocks; 2 threads: block ranges, step_loop.cpp)
  for (int threads : {1, 2}) {
    Moving a = moving_packing(threads);
    Moving b = moving_packing(threads);
    steps(a.model, a.state, 30);
    for (int q = 0; q < 30; ++q) {
      update_neighbours(b.model, b.state);
      contact_forces(b.model, b.state);
      integrate(b.model, b.state);
      apply_walls(b.model, b.state);
      b.state.time_s += b.state.dt_s;
      ++b.state.step;
    }
    double dmax = 0.0;
    for (std::size_t p = 0; p < a.model.n_particles; ++p)
      dmax = std::max(dmax, (a.state.position[p] - b.state.position[p]).norm());
    // positions ~1e-3 m: rounding differences are ~1e-19 m per step
    EXPECT_LT(dmax, 1e-15) << threads << " threads";
    EXPECT_EQ(a.state.step, b.state.step);
    EXPECT_EQ(a.state.n_neighbour_rebuilds, b.state.n_neighbour_rebuilds);
    EXPECT_GT(a.state.n_neighbour_rebuilds, 1);  // the list was rebuilt on the way
  }
}

// The vector (AVX2, 4 contacts at a time) and the scalar law are two texts of one law
// (contact_forces.cpp says why): on a scene where bonds break in tension and in shear,
// frictional contacts slide, broken bonds re-form and particles press on the walls, the
// fused steps give the same bits whether the common contacts go through the vector path or
// every contact through the scalar law.
namespace {

struct Scene {
  Model model;
  State state;
};

Scene breaking_scene(bool rebond, double unloading_ratio = 1.0) {
  test::BondedPackingSpec spec;
  spec.n_particles = 700;
  spec.seed = 9;
  Packing p = test::bonded_lattice_packing(spec);
  // Compressed by 4 % about the centre: unbonded neighbours and the walls push
  Vec3 centre = Vec3::Zero();
  for (const Vec3& x : p.position) centre += x / static_cast<double>(p.position.size());
  for (Vec3& x : p.position) x = centre + 0.96 * (x - centre);
  for (std::size_t q = 0; q < p.material.size(); ++q) p.material[q] = (q % 3 == 0) ? kCoating : kMatrix;
  MaterialParams matrix;
  matrix.young_Pa = 6.7e6;
  matrix.bond_strength_Pa = 2e3;  // weak: bonds break under the imposed motion
  MaterialParams coating = matrix;
  coating.young_Pa = 13.6e6;
  coating.bond_strength_Pa = 5e3;
  coating.friction_deg = 18.0;
  DemSettings set;
  set.n_threads = 1;
  set.rebond = rebond;
  set.unloading_stiffness_ratio = unloading_ratio;
  set.gravity_m_s2 = Vec3(0.0, 0.0, -9.81);
  Scene sc{make_model(p, {matrix, coating}, set), {}};
  sc.state = make_state(sc.model, p);
  // Six walls pressing on the outer particles by 0.1 r; the top one moves down
  for (int w = 0; w < 6; ++w) {
    const int axis = w / 2;
    double pos = (w % 2 == 0) ? 1e9 : -1e9;
    for (std::size_t q = 0; q < p.radius.size(); ++q)
      pos = (w % 2 == 0) ? std::min(pos, p.position[q][axis] - p.radius[q]) : std::max(pos, p.position[q][axis] + p.radius[q]);
    Wall& wall = sc.state.walls[static_cast<std::size_t>(w)];
    wall.mode = WallMode::kFixed;
    wall.position_m = pos + ((w % 2 == 0) ? 0.1 : -0.1) * spec.radius_m;
  }
  sc.state.walls[5].mode = WallMode::kVelocity;
  sc.state.walls[5].velocity_m_s = -0.05;
  Rng rng(23);
  const double speed = 0.05;  // [m s^-1]
  for (std::size_t q = 0; q < sc.model.n_particles; ++q) {
    sc.state.velocity[q] = speed * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    sc.state.angular_velocity[q] =
        speed / sc.model.radius[q] * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  }
  return sc;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

}  // namespace

TEST(ContactKernel, VectorAndScalarLawsAgreeBitForBit) {
  // (λ = 4: the plastic unbonded law, which the vector path hands to the scalar one)
  for (auto [rebond, lambda] : {std::pair{false, 1.0}, std::pair{true, 1.0}, std::pair{false, 4.0}}) {
    SCOPED_TRACE(std::string(rebond ? "rebond" : "no rebond") + ", λ " + std::to_string(lambda));
    Scene vec = breaking_scene(rebond, lambda), sca = breaking_scene(rebond, lambda);
    std::size_t n_sliding = 0, n_wall_contacts = 0;
    for (int chunk = 0; chunk < 10; ++chunk) {
      detail::use_scalar_contact_law_only(false);
      steps(vec.model, vec.state, 20);
      detail::use_scalar_contact_law_only(true);
      steps(sca.model, sca.state, 20);
      detail::use_scalar_contact_law_only(false);
      const Contacts& c = vec.state.contacts;
      for (std::size_t k = 0; k < c.size(); ++k) {
        if (!(c.flags[k] & kTouching) || (c.flags[k] & kBonded) || c.normal_force[k] <= 0.0) continue;
        const auto i = static_cast<std::size_t>(c.i[k]), j = static_cast<std::size_t>(c.j[k]);
        const double tan_phi = vec.model.pair_tan_friction[static_cast<std::size_t>(vec.model.material[i]) *
                                                               vec.model.materials.size() +
                                                           static_cast<std::size_t>(vec.model.material[j])];
        if (c.shear_force[k].norm() >= (1.0 - 1e-12) * c.normal_force[k] * tan_phi) ++n_sliding;
      }
      for (const Wall& w : vec.state.walls) n_wall_contacts += static_cast<std::size_t>(w.n_contacts);
    }
    ASSERT_EQ(vec.state.step, sca.state.step);
    EXPECT_TRUE(same_bits(vec.state.position, sca.state.position));
    EXPECT_TRUE(same_bits(vec.state.velocity, sca.state.velocity));
    EXPECT_TRUE(same_bits(vec.state.angular_velocity, sca.state.angular_velocity));
    EXPECT_TRUE(same_bits(vec.state.force, sca.state.force));
    EXPECT_TRUE(same_bits(vec.state.torque, sca.state.torque));
    EXPECT_TRUE(same_bits(vec.state.contacts.shear_force, sca.state.contacts.shear_force));
    EXPECT_TRUE(same_bits(vec.state.contacts.flags, sca.state.contacts.flags));
    EXPECT_TRUE(same_bits(vec.state.bond_broken, sca.state.bond_broken));
    EXPECT_TRUE(same_bits(vec.state.contacts.plastic_penetration, sca.state.contacts.plastic_penetration));
    if (lambda > 1.0) {
      const auto& dp = vec.state.contacts.plastic_penetration;
      EXPECT_GT(std::count_if(dp.begin(), dp.end(), [](double d) { return d > 0.0; }), 10) << "plastic contacts";
    }
    ASSERT_EQ(vec.state.cracks.size(), sca.state.cracks.size());
    for (std::size_t q = 0; q < vec.state.cracks.size(); ++q) EXPECT_EQ(vec.state.cracks[q].bond, sca.state.cracks[q].bond);
    // The scene exercises every case
    std::size_t n_tensile = 0, n_shear = 0;
    for (const CrackRecord& cr : vec.state.cracks) (cr.mode == CrackMode::kTensile ? n_tensile : n_shear) += 1;
    EXPECT_GT(n_tensile, 10u);
    EXPECT_GT(n_shear, 10u);
    EXPECT_GT(n_sliding, 10u);
    EXPECT_GT(n_wall_contacts, 10u);
    // With rebond, bonds re-formed: more breaks recorded than bonds broken at the end
    const auto n_broken_now = static_cast<std::size_t>(std::count(vec.state.bond_broken.begin(), vec.state.bond_broken.end(), 1));
    if (rebond) {
      EXPECT_GT(vec.state.cracks.size(), n_broken_now + 10);
    }
    std::printf("%s, λ %g: %zu tensile and %zu shear breaks, %zu sliding contact samples, %zu wall contact samples\n",
                rebond ? "rebond" : "no rebond", lambda, n_tensile, n_shear, n_sliding, n_wall_contacts);
  }
}
