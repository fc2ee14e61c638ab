// Contact law (core/src/dem/contact_forces.cpp) against hand-worked two-sphere cases:
// Hertz-free linear impact, JCFpm tensile and shear limits, crack records, torques, and the
// optional plastic (Walton–Braun) law of unbonded contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "../../support/dem_scenes.hpp"
#include "drilos/base/error.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

namespace {

constexpr double kR = 1e-3;      // [m]
constexpr double kE = 1e7;       // [Pa]
constexpr double kRho = 2640.0;  // [kg m^-3]

MaterialParams material(double sigma_t = 1e3) {
  MaterialParams m;
  m.young_Pa = kE;
  m.bond_strength_Pa = sigma_t;
  m.density_kg_m3 = kRho;
  return m;
}

DemSettings undamped(double dt = 0.0) {
  DemSettings s;
  s.local_damping = 0.0;
  s.fixed_dt_s = dt;
  s.n_threads = 1;
  return s;
}

double sphere_mass(double r) { return kRho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

// Relative velocity, contact duration and restitution of a head-on impact of two equal
// spheres, undamped, with the contact start and end interpolated between steps.
struct Impact {
  double duration, restitution;
};
Impact head_on_impact(double dt_fraction) {
  const double kn = kE * kR;  // 2 E R E R / (E R + E R)
  const double m_eff = 0.5 * sphere_mass(kR);
  const double t_contact = std::numbers::pi * std::sqrt(m_eff / kn);
  Packing p = test::two_spheres(kR, kR, 2.0 * kR * 1.001);
  const Model model = make_model(p, {material()}, undamped(dt_fraction * t_contact));
  State s = make_state(model, p);
  test::walls_off(s);
  const double v0 = 0.01;  // [m/s] each, towards the other
  s.velocity[0] = Vec3(v0, 0, 0);
  s.velocity[1] = Vec3(-v0, 0, 0);
  double t_start = -1, t_end = -1;
  double gap_prev = (s.position[1] - s.position[0]).norm() - 2 * kR;
  for (int k = 0; k < 100000 && t_end < 0; ++k) {
    step(model, s);
    const double gap = (s.position[1] - s.position[0]).norm() - 2 * kR;
    // the gap evolves linearly outside contact: interpolate its zero crossings
    if (t_start < 0 && gap < 0 && gap_prev >= 0) t_start = s.time_s - s.dt_s * gap / (gap - gap_prev);
    if (t_start >= 0 && gap >= 0 && gap_prev < 0) t_end = s.time_s - s.dt_s * gap / (gap - gap_prev);
    gap_prev = gap;
  }
  EXPECT_GT(t_end, 0.0);
  const double v_rel = (s.velocity[1] - s.velocity[0]).norm();
  return {(t_end - t_start) / t_contact, v_rel / (2 * v0)};
}

}  // namespace

TEST(ContactLaw, HeadOnImpactDurationIsPiSqrtMeffOverKnAtTwoTimeSteps) {
  for (double fraction : {1.0 / 40.0, 1.0 / 160.0}) {
    const Impact r = head_on_impact(fraction);
    EXPECT_NEAR(r.duration, 1.0, 0.01) << "dt = t_contact × " << fraction;
    EXPECT_NEAR(r.restitution, 1.0, 0.01) << "dt = t_contact × " << fraction;
  }
}

TEST(ContactLaw, LocalDampingMakesImpactInelastic) {
  // Cundall damping 0.1 removes energy: restitution below 1 (and above 0)
  Packing p = test::two_spheres(kR, kR, 2.0 * kR * 1.001);
  DemSettings set = undamped();
  set.local_damping = 0.1;
  const Model model = make_model(p, {material()}, set);
  State s = make_state(model, p);
  test::walls_off(s);
  s.velocity[0] = Vec3(0.01, 0, 0);
  s.velocity[1] = Vec3(-0.01, 0, 0);
  steps(model, s, 4000);
  const double vr = s.velocity[1].x() - s.velocity[0].x();
  EXPECT_GT(vr, 0.0);
  EXPECT_LT(vr, 0.02 * 0.95);
}

TEST(ContactLaw, NormalStiffnessIsHarmonicMeanOfERForUnequalSpheres) {
  // kn = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2): a static overlap δ gives |F| = kn δ
  const double r1 = 1e-3, r2 = 2e-3, delta = 1e-6;
  Packing p = test::two_spheres(r1, r2, r1 + r2 - delta);
  p.material = {0, 1};
  MaterialParams m1 = material(), m2 = material();
  m2.young_Pa = 3e7;
  const Model model = make_model(p, {m1, m2}, undamped(1e-7));
  State s = make_state(model, p);
  test::walls_off(s);
  update_neighbours(model, s, true);
  contact_forces(model, s);
  const double kn = 2 * kE * r1 * 3e7 * r2 / (kE * r1 + 3e7 * r2);
  EXPECT_NEAR(s.force[1].x() / (kn * delta), 1.0, 1e-9);
  EXPECT_NEAR(s.force[0].x() / (-kn * delta), 1.0, 1e-9);
  EXPECT_NEAR(critical_time_step(model, s), std::sqrt(sphere_mass(r1) / kn), 1e-12 * std::sqrt(sphere_mass(r1) / kn));
}

namespace {

// Two bonded equal spheres at rest distance d0 (bond rest penetration 2R − d0).
struct BondedPair {
  Packing packing;
  Model model;
  State state;
};
BondedPair bonded_pair(double d0, const MaterialParams& m, double factor = 1.0) {
  BondedPair b;
  b.packing = test::two_spheres(kR, kR, d0);
  b.packing.bonds = {{0, 1, factor}};
  b.model = make_model(b.packing, {m}, undamped(1e-7));
  b.state = make_state(b.model, b.packing);
  test::walls_off(b.state);
  return b;
}

// Places sphere 1 at distance d from sphere 0 and evaluates the contact forces once.
void evaluate_at(BondedPair& b, double d, const Vec3& v1 = Vec3::Zero()) {
  b.state.position[1] = Vec3(d, 0, 0);
  b.state.velocity[1] = v1;
  update_neighbours(b.model, b.state, true);
  contact_forces(b.model, b.state);
}

}  // namespace

TEST(ContactLaw, BondBreaksAtTensileStrengthTimesArea) {
  const double sigma_t = 1234.0, factor = 0.8;
  const MaterialParams m = material(sigma_t);
  const double d0 = 2 * kR * 0.999;  // initial overlap: the rest state of the bond
  const double kn = kE * kR;
  const double fn_max = factor * sigma_t * std::numbers::pi * kR * kR;
  for (double rel : {1.0 - 1e-6, 1.0 + 1e-6}) {
    BondedPair b = bonded_pair(d0, m, factor);
    const double stretch = rel * fn_max / kn;  // D = −stretch
    evaluate_at(b, d0 + stretch);
    if (rel < 1.0) {
      EXPECT_EQ(b.state.bond_broken[0], 0) << "intact just below σt A";
      EXPECT_NEAR(-b.state.contacts.normal_force[0] / fn_max, rel, 1e-9) << "tension kn D";
      EXPECT_NEAR(b.state.force[1].x() / (-rel * fn_max), 1.0, 1e-9) << "the bond pulls sphere 1 back";
      EXPECT_TRUE(b.state.cracks.empty());
    } else {
      EXPECT_EQ(b.state.bond_broken[0], 1) << "broken just above σt A";
      ASSERT_EQ(b.state.cracks.size(), 1u);
      const CrackRecord& c = b.state.cracks[0];
      EXPECT_EQ(c.mode, CrackMode::kTensile);
      EXPECT_NEAR(c.area_m2, std::numbers::pi * kR * kR, 1e-20);
      EXPECT_NEAR(c.normal.x(), 1.0, 1e-12);
      // contact point: middle of the overlap (here of the gap) between the spheres
      EXPECT_NEAR(c.point.x(), 0.5 * (d0 + stretch), 1e-15);
      EXPECT_EQ(c.i, 0);
      EXPECT_EQ(c.j, 1);
      EXPECT_EQ(c.bond, 0);
      // a broken bond in tension carries nothing
      EXPECT_EQ(b.state.force[1].norm(), 0.0);
    }
  }
}

TEST(ContactLaw, BondShearedBreaksAtCohesionPlusFrictionTimesNormalForce) {
  // |Fs| limit = c A + Fn tan φ with Fn from a compression of the bond
  const double sigma_t = 500.0, cohesion = 800.0, phi = 30.0, phi_res = 20.0;
  MaterialParams m = material(sigma_t);
  m.cohesion_Pa = cohesion;
  m.friction_deg = phi;
  m.residual_friction_deg = phi_res;
  const double d0 = 2 * kR;  // bond at rest when touching
  const double kn = kE * kR, ks = 0.3 * kn, dt = 1e-7;
  const double area = std::numbers::pi * kR * kR;
  const double compression = 2e-7;  // [m] → Fn = kn × compression
  const double fn = kn * compression;
  const double fs_max = cohesion * area + fn * std::tan(phi * std::numbers::pi / 180.0);
  for (double rel : {1.0 - 1e-6, 1.0 + 1e-6}) {
    BondedPair b = bonded_pair(d0, m);
    // a tangential velocity v gives |Fs| = ks v dt in one evaluation
    const double v = rel * fs_max / (ks * dt);
    evaluate_at(b, d0 - compression, Vec3(0, v, 0));
    if (rel < 1.0) {
      EXPECT_EQ(b.state.bond_broken[0], 0);
      EXPECT_NEAR(b.state.contacts.shear_force[0].norm() / fs_max, rel, 1e-9);
      EXPECT_LT(b.state.contacts.shear_force[0].y(), 0.0) << "shear force opposes the sliding of sphere 1";
    } else {
      EXPECT_EQ(b.state.bond_broken[0], 1);
      ASSERT_EQ(b.state.cracks.size(), 1u);
      EXPECT_EQ(b.state.cracks[0].mode, CrackMode::kShear);
      EXPECT_NEAR(b.state.cracks[0].area_m2, area, 1e-20);
      EXPECT_NEAR(b.state.cracks[0].normal.x(), 1.0, 1e-12);
      EXPECT_NEAR(b.state.cracks[0].point.x(), 0.5 * (d0 - compression), 1e-15);
      // now a cohesionless frictional contact at the residual friction angle
      EXPECT_NEAR(b.state.contacts.shear_force[0].norm(), fn * std::tan(phi_res * std::numbers::pi / 180.0),
                  1e-9 * fn);
      EXPECT_TRUE(b.state.contacts.flags[0] & kBrokenBond);
      EXPECT_NEAR(b.state.contacts.normal_force[0], fn, 1e-9 * fn) << "still carries compression";
    }
  }
}

TEST(ContactLaw, TensionLowersTheShearLimit) {
  // Fs,max = c A + Fn tan φ with Fn < 0 (tension): a shear force below c A breaks the bond
  MaterialParams m = material(1e4);
  m.cohesion_Pa = 1e3;
  const double kn = kE * kR, ks = 0.3 * kn, dt = 1e-7, area = std::numbers::pi * kR * kR;
  const double stretch = 1e-7, fn = -kn * stretch;
  const double fs_max = 1e3 * area + fn * std::tan(std::numbers::pi / 6.0);
  ASSERT_GT(fs_max, 0.0);
  for (double rel : {0.999, 1.001}) {
    BondedPair b = bonded_pair(2 * kR, m);
    evaluate_at(b, 2 * kR + stretch, Vec3(0, 0, rel * fs_max / (ks * dt)));
    EXPECT_EQ(b.state.bond_broken[0], rel < 1.0 ? 0 : 1) << rel;
    if (rel > 1.0) {
      ASSERT_EQ(b.state.cracks.size(), 1u);
      EXPECT_EQ(b.state.cracks[0].mode, CrackMode::kShear);
    }
  }
}

TEST(ContactLaw, BondPulledQuasiStaticallyBreaksAtItsStrength) {
  // A slowly growing external force pulls a bonded pair apart (damped): the bond tension at
  // the last intact step and the break both match σt A, and the crack keeps its stage label.
  const double sigma_t = 1000.0;
  const MaterialParams m = material(sigma_t);
  BondedPair b = bonded_pair(2 * kR, m);
  DemSettings set = undamped();
  set.local_damping = 0.3;
  b.model = make_model(b.packing, {m}, set);
  b.state = make_state(b.model, b.packing);
  test::walls_off(b.state);
  b.state.stage = 7;
  const double fn_max = sigma_t * std::numbers::pi * kR * kR;
  double last_tension = 0.0;
  const int n_ramp = 200000;
  for (int k = 0; k < 2 * n_ramp && b.state.cracks.empty(); ++k) {
    const double f = fn_max * 1.5 * k / n_ramp;
    b.state.external_force[0] = Vec3(-f, 0, 0);
    b.state.external_force[1] = Vec3(f, 0, 0);
    if (!b.state.bond_broken[0] && !b.state.contacts.normal_force.empty())
      last_tension = -b.state.contacts.normal_force[0];
    step(b.model, b.state);
  }
  ASSERT_EQ(b.state.cracks.size(), 1u);
  EXPECT_EQ(b.state.cracks[0].mode, CrackMode::kTensile);
  EXPECT_EQ(b.state.cracks[0].stage, 7);
  EXPECT_LE(last_tension, fn_max);
  EXPECT_NEAR(last_tension / fn_max, 1.0, 1e-3);
}

TEST(ContactLaw, ObliqueImpactConservesLinearAndAngularMomentum) {
  // Shear forces spin the spheres; torques (R − δ/2) n × (−F) balance the moment of the
  // contact forces, so Σ (x × m v + I ω) is conserved (undamped)
  Packing p = test::two_spheres(kR, 0.7 * kR, 1.8 * kR);
  p.position[1] = Vec3(1.8 * kR, 0.8 * kR, 0.1 * kR);
  const Model model = make_model(p, {material()}, undamped());
  State s = make_state(model, p);
  test::walls_off(s);
  s.velocity[0] = Vec3(0.02, 0.0, 0.0);
  s.velocity[1] = Vec3(-0.02, 0.0, 0.01);
  const auto momentum = [&] {
    Vec3 lin = Vec3::Zero(), ang = Vec3::Zero();
    for (int q = 0; q < 2; ++q) {
      lin += model.mass[q] * s.velocity[q];
      ang += s.position[q].cross(model.mass[q] * s.velocity[q]) + model.inertia[q] * s.angular_velocity[q];
    }
    return std::pair{lin, ang};
  };
  const auto [lin0, ang0] = momentum();
  bool spun = false;
  for (int k = 0; k < 20000; ++k) {
    step(model, s);
    spun = spun || s.angular_velocity[0].norm() > 0.0;
  }
  EXPECT_TRUE(spun) << "the shear force must make the spheres rotate";
  const auto [lin1, ang1] = momentum();
  EXPECT_LT((lin1 - lin0).norm(), 1e-12 * lin0.norm() + 1e-18);
  // Σ x(t + dt) × m v(t + dt/2) + I ω is an exact invariant of the scheme when the torque
  // arms match the moment arms (round-off only)
  EXPECT_LT((ang1 - ang0).norm(), 1e-10 * ang0.norm());
}

TEST(ContactLaw, BrokenBondReformsOnRecontactOnlyWhenRebondingIsOn) {
  // Break a bond in tension, bring the spheres back into contact: with rebond the bond is
  // intact again and holds tension up to the same σt A; without, it stays a plain contact.
  const double sigma_t = 1000.0;
  const double kn = kE * kR, fn_max = sigma_t * std::numbers::pi * kR * kR;
  for (bool rebond : {false, true}) {
    BondedPair b = bonded_pair(2 * kR, material(sigma_t));
    DemSettings set = undamped(1e-7);
    set.rebond = rebond;
    b.model = make_model(b.packing, {material(sigma_t)}, set);
    b.state = make_state(b.model, b.packing);
    test::walls_off(b.state);
    evaluate_at(b, 2 * kR + 1.01 * fn_max / kn);  // break in tension
    ASSERT_EQ(b.state.bond_broken[0], 1);
    evaluate_at(b, 2 * kR + 3.0 * fn_max / kn);   // apart
    evaluate_at(b, 2 * kR - 1e-9);                // touching again
    EXPECT_EQ(b.state.bond_broken[0], rebond ? 0 : 1) << "rebond " << rebond;
    // pulled to 0.9 σt A in tension (from the new rest state, touching)
    b.state.position[1] = Vec3(2 * kR + 0.9 * fn_max / kn, 0, 0);
    contact_forces(b.model, b.state);
    if (rebond) {
      EXPECT_EQ(b.state.bond_broken[0], 0);
      EXPECT_NEAR(b.state.force[1].x() / (-0.9 * fn_max), 1.0, 1e-3) << "the re-formed bond pulls back";
      b.state.position[1] = Vec3(2 * kR + 1.01 * fn_max / kn, 0, 0);
      contact_forces(b.model, b.state);
      EXPECT_EQ(b.state.bond_broken[0], 1) << "and breaks again at the same strength";
      EXPECT_EQ(b.state.cracks.size(), 2u);
    } else {
      EXPECT_EQ(b.state.force[1].norm(), 0.0) << "no cohesion without re-bonding";
      EXPECT_EQ(b.state.cracks.size(), 1u);
    }
  }
}

namespace {

// Two unbonded equal spheres (kn = E R), sphere 1 placed at overlap δ and the contacts
// evaluated once per placement, with the contact history carried from one to the next.
struct PlainPair {
  Packing packing;
  Model model;
  State state;
  double force_at(double overlap) {
    state.position[1] = Vec3(2 * kR - overlap, 0, 0);
    update_neighbours(model, state, false);
    contact_forces(model, state);
    return state.force[1].x();  // repulsion on sphere 1 (pushed towards +x), > 0
  }
};
PlainPair plain_pair(double unloading_ratio) {
  PlainPair pp;
  pp.packing = test::two_spheres(kR, kR, 2 * kR * 1.0001);
  DemSettings set = undamped(1e-7);
  set.unloading_stiffness_ratio = unloading_ratio;
  pp.model = make_model(pp.packing, {material()}, set);
  pp.state = make_state(pp.model, pp.packing);
  test::walls_off(pp.state);
  return pp;
}

}  // namespace

TEST(ContactLaw, PlasticUnbondedContactUnloadsAlongLambdaKnAndKeepsOneMinusOneOverLambdaOfItsOverlap) {
  // Walton–Braun by hand: load to δm along kn δ; unload along λ kn (δ − δm (1 − 1/λ)), zero
  // force below δp = δm (1 − 1/λ); reload along the same line to δm, then kn δ again. The
  // cycle dissipates ½ kn δm² (1 − 1/λ).
  const double kn = kE * kR, lambda = 4.0, dm = 1e-6;  // [N/m], [-], [m]
  const double dp = dm * (1.0 - 1.0 / lambda);
  PlainPair pp = plain_pair(lambda);
  const int n = 400;
  double work = 0.0, f_prev = 0.0, d_prev = 0.0;  // ∫ F dδ over the cycle, trapezoids
  const auto go = [&](double d) {
    const double f = pp.force_at(d);
    work += 0.5 * (f + f_prev) * (d - d_prev);
    f_prev = f, d_prev = d;
    return f;
  };
  for (int q = 1; q <= n; ++q) {  // loading
    const double d = dm * q / n;
    EXPECT_NEAR(go(d), kn * d, 1e-9 * kn * dm) << "loading at δ = " << d;
  }
  EXPECT_NEAR(pp.state.contacts.plastic_penetration[0], dp, 1e-12 * dm);
  for (int q = n - 1; q >= 0; --q) {  // unloading to δ = 0 (still touching down to δp)
    const double d = dm * q / n;
    const double expected = std::max(0.0, lambda * kn * (d - dp));
    EXPECT_NEAR(go(d), expected, 1e-9 * kn * dm) << "unloading at δ = " << d;
  }
  EXPECT_NEAR(work, 0.5 * kn * dm * dm * (1.0 - 1.0 / lambda), 1e-3 * 0.5 * kn * dm * dm);
  // Reloading (the contact ended at δ = 0 and starts again with no memory)
  EXPECT_EQ(pp.state.contacts.plastic_penetration[0], 0.0) << "a contact that ended forgets its plastic state";
  for (int q = 1; q <= n / 2; ++q) go(dm * q / n);
  for (int q = n / 2 - 1; q >= n / 4; --q) go(dm * q / n);  // a partial unloading from δm/2
  EXPECT_NEAR(pp.force_at(dm * 0.45), lambda * kn * (0.45 - 0.5 * (1.0 - 1.0 / lambda)) * dm, 1e-9 * kn * dm);
  EXPECT_NEAR(pp.force_at(dm * 0.5), kn * 0.5 * dm, 1e-9 * kn * dm) << "reloading meets the loading line at δmax";
  EXPECT_NEAR(pp.force_at(dm * 0.6), kn * 0.6 * dm, 1e-9 * kn * dm) << "and follows it beyond";
  // The recoverable energy of the contact is what its unloading line holds: ½ F² / (λ kn)
  const Energies e = energies(pp.model, pp.state);
  EXPECT_NEAR(e.elastic_normal, 0.5 * std::pow(kn * 0.6 * dm, 2) / (lambda * kn), 1e-9 * e.elastic_normal);
}

TEST(ContactLaw, UnloadingRatioOneIsTheElasticLawAndBondsStayElastic) {
  // λ = 1: unloading retraces loading, no plastic state (the hash of the bench_dem scene, which
  // has no plastic state, is unchanged by the law); with λ = 4 an intact bond still unloads
  // along kn D
  PlainPair elastic = plain_pair(1.0);
  for (double d : {2e-7, 8e-7, 3e-7, 1e-8}) {
    EXPECT_NEAR(elastic.force_at(d), kE * kR * d, 1e-9 * kE * kR * 1e-6) << "δ = " << d;
    EXPECT_EQ(elastic.state.contacts.plastic_penetration[0], 0.0);
  }
  const double kn = kE * kR;
  BondedPair b = bonded_pair(2 * kR, material(1e6));
  DemSettings set = undamped(1e-7);
  set.unloading_stiffness_ratio = 4.0;
  b.model = make_model(b.packing, {material(1e6)}, set);
  b.state = make_state(b.model, b.packing);
  test::walls_off(b.state);
  for (double d : {1e-6, 0.4e-6, -0.3e-6}) {  // compressed, partly released, in tension
    evaluate_at(b, 2 * kR - d);
    EXPECT_NEAR(b.state.force[1].x(), kn * d, 1e-9 * kn * 1e-6) << "bond at δ = " << d;
  }
  EXPECT_EQ(b.state.bond_broken[0], 0);
  // The time step follows the stiffer unloading line: a lone touching pair, dt ∝ 1/√k
  PlainPair soft = plain_pair(1.0), stiff = plain_pair(4.0);
  soft.force_at(5e-7);
  stiff.force_at(5e-7);
  update_neighbours(soft.model, soft.state, true);
  update_neighbours(stiff.model, stiff.state, true);
  EXPECT_NEAR(critical_time_step(stiff.model, stiff.state) / critical_time_step(soft.model, soft.state), 0.5, 1e-12);
}

TEST(ContactLaw, UnloadingRatioBelowOneIsRefusedByName) {
  DemSettings set = undamped(1e-7);
  set.unloading_stiffness_ratio = 0.5;
  const Packing p = test::two_spheres(kR, kR, 2 * kR);
  try {
    (void)make_model(p, {material()}, set);
    FAIL() << "accepted λ = 0.5";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unloading_stiffness_ratio"), std::string::npos) << e.what();
  }
}
