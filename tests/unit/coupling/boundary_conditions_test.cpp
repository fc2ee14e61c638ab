// The sand-box sample's boundary conditions (issue 11): air on any set of faces and laterally
// unconfined sides (membranes), checked against linear elasticity with the moduli of the
// same bonded block measured independently by loading it through stiff servo walls.
//
// A saturated sample under suction pc is loaded on every face whose pore water meets the air
// (menisci) or a membrane that the atmosphere presses on; rigid walls carry the rest. The
// load is pc over the water-filled part of each face: on this small block the outer half
// grain of each face holds air, so the stresses over the box faces are 0.7–0.9 pc; they are measured from the applied fluid forces (the force through each
// mid-plane over the box area). For a linear-elastic isotropic block:
//   all free faces in the air, sides unconfined     ε_v = (σx + σy + σz) / (3K)
//   top-only air, sides rigid (oedometer)           ε_z = σz / M
//   top-only air, sides membranes                   ε_z = S11 σz + S12 (σx + σy)
// with K (isotropic) and M (oedometric) measured by loading the same block through stiff
// servo walls. The block is an FCC lattice along the axes, elastically cubic: C11 = M,
// C12 = (3K − M)/2, and the normal compliances S11 = (C11 + C12)/((C11 − C12)(C11 + 2 C12)),
// S12 = −C12/((C11 − C12)(C11 + 2 C12)) need no shear modulus (isotropy is the special case).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "../../support/random_packing.hpp"
#include "coupling/run_context.hpp"
#include "drilos/base/error.hpp"
#include "drilos/core/dem.hpp"
#include "drilos/core/drainage_run.hpp"
#include "drilos/core/pore_network.hpp"
#include "test_scene.hpp"

namespace {

using namespace drilos::core;

constexpr double kYoung = 1.0e6;  // [Pa]
constexpr double kPc = 1000.0;    // [Pa] below every entry pressure of the block: stays saturated

// One bonded aggregate (an FCC block without vacancies, 6 cells = 864 grains across 13 grain
// layers) whose bonds never break. On 4 cells (5 grains across) the membrane case deviates
// by 5.5 % from the elastic prediction, on 6 cells by < 5 %: the surface layer's share.
Packing block(int cells = 6) {
  drilos::test::SceneSettings sc;
  sc.cells_x = sc.cells_y = sc.cells_z = cells;
  sc.vacancy_fraction = 0.0;
  sc.blocks_per_axis = 1;
  sc.seed = 3;
  return drilos::test::fcc_packing(sc);
}

MaterialParams elastic() {
  MaterialParams m;
  m.young_Pa = kYoung;
  m.bond_strength_Pa = 1e12;
  return m;
}

// Quasi-static numerics: no gravity, strong local damping (equilibria do not depend on it),
// walls 1000 × stiffer than the grains so that their compliance is negligible.
DemSettings numerics() {
  DemSettings d;
  d.gravity_m_s2 = Vec3::Zero();
  d.local_damping = 0.7;
  d.wall_young_Pa = 1e3 * kYoung;
  return d;
}

// Least-squares affine fit u = a + G x of the particle displacements: the block's strain
// tensor (compression negative) from every grain, the same measure for every loading.
Eigen::Matrix3d fitted_strain(const std::vector<Vec3>& x0, const std::vector<Vec3>& x1) {
  const auto n = static_cast<Eigen::Index>(x0.size());
  Eigen::MatrixXd A(n, 4);
  Eigen::MatrixXd U(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    A.row(i) << x0[static_cast<std::size_t>(i)].transpose(), 1.0;
    U.row(i) = (x1[static_cast<std::size_t>(i)] - x0[static_cast<std::size_t>(i)]).transpose();
  }
  const Eigen::MatrixXd coef = A.colPivHouseholderQr().solve(U);  // 4 × 3
  const Eigen::Matrix3d G = coef.topRows(3).transpose();
  return 0.5 * (G + G.transpose());
}

// Strain of the block loaded through servo walls at `stress` [Pa]: on all six faces
// (isotropic) or on the top only with the rigid side and bottom walls (oedometer).
Eigen::Matrix3d wall_test(const Packing& p, bool isotropic, double stress) {
  const Model model = make_model(p, {elastic(), elastic()}, numerics());
  State state = make_state(model, p);
  for (int w = 0; w < 6; ++w) {
    Wall& wall = state.walls[static_cast<std::size_t>(w)];
    if (isotropic || w == 5) {
      wall.mode = WallMode::kStress;
      wall.target_stress_Pa = stress;
    }
  }
  EquilibriumSettings es;
  es.tolerance = 1e-4;
  es.check_interval = 200;
  es.max_steps = 400'000;
  const EquilibriumReport eq = equilibrate(model, state, es);
  EXPECT_TRUE(eq.converged) << "wall test, ratio " << eq.ratio;
  return fitted_strain(p.position, state.position);
}

struct SuctionResult {
  Eigen::Matrix3d strain;  // fitted strain tensor [-]
  Vec3 stress;             // [Pa] compressive normal stress through each mid-plane
};

// Strain of the block drained (saturated) at one suction with the given boundaries, and the
// stresses the fluid (and the walls) put on it: through the mid-plane normal to axis a, the
// inward fluid force on the grains of the upper half plus the upper wall's contact force,
// over the box face area.
SuctionResult suction_test(const Packing& p, std::uint8_t air_faces, LateralBoundary lateral) {
  SimulationSettings s;
  s.drainage.pc_steps = {kPc};
  s.drainage.air_faces = air_faces;
  s.lateral = lateral;
  s.settle = false;
  s.bridges = false;
  s.permeability = s.tortuosity = s.section = false;
  s.materials = {elastic(), elastic()};
  s.dem = numerics();
  s.equilibrium_tolerance = 1e-4;
  s.equilibrium_check_interval = 200;
  s.equilibrium_max_steps = 400'000;
  Vec3 inward = Vec3::Zero();
  RunOptions o;
  o.on_step = [&](const StepView& v) {
    std::vector<Vec3> f;
    fluid_forces(v.network, v.drainage, f);
    const Vec3 mid = 0.5 * (p.box_lo + p.box_hi);
    for (std::size_t i = 0; i < f.size(); ++i)
      for (int a = 0; a < 3; ++a)
        if (v.position[i][a] > mid[a]) inward[a] -= f[i][a];
  };
  const RunResult r = run_drainage(p, s, o);
  EXPECT_TRUE(r.steps.at(0).converged);
  EXPECT_GT(r.steps.at(0).saturation, 0.99) << "the block must stay saturated at this suction";
  const Vec3 L = p.box_hi - p.box_lo;
  SuctionResult out;
  for (int a = 0; a < 3; ++a) {
    const double wall = r.steps.at(0).wall_force[static_cast<std::size_t>(2 * a + 1)];  // upper wall
    out.stress[a] = (inward[a] + wall) / (L[(a + 1) % 3] * L[(a + 2) % 3]);
  }
  out.strain = fitted_strain(p.position, r.final_position);
  return out;
}

constexpr std::uint8_t kTopAndSides =
    face_bit(kFaceZmax) | face_bit(kFaceXmin) | face_bit(kFaceXmax) | face_bit(kFaceYmin) | face_bit(kFaceYmax);

}  // namespace

TEST(UnconfinedSample, SuctionOnEveryFreeFaceShrinksItByTheStrainOfItsMeasuredBulkModulus) {
  const Packing p = block();
  const double K = -kPc / wall_test(p, true, kPc).trace();  // [Pa]
  ASSERT_GT(K, 0.0);
  const SuctionResult r = suction_test(p, kTopAndSides, LateralBoundary::kMembrane);
  // The air on the sides loads them: every face compressed by a good part of pc
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(r.stress[a], 0.6 * kPc) << "axis " << a;
    EXPECT_LT(r.stress[a], 1.0 * kPc) << "axis " << a;
  }
  const double ev = -r.strain.trace();
  const double predicted = r.stress.sum() / (3.0 * K);
  EXPECT_NEAR(ev, predicted, 0.05 * predicted) << "K " << K << " Pa; stresses " << r.stress.transpose()
                                               << " Pa; strain " << r.strain;
}

TEST(UnconfinedSample, ConfinedAndUnconfinedTopSuctionStrainsFollowTheMeasuredModuli) {
  const Packing p = block();
  const double K = -kPc / wall_test(p, true, kPc).trace();  // bulk modulus [Pa]
  const double M = -kPc / wall_test(p, false, kPc)(2, 2);   // constrained modulus [Pa]
  ASSERT_GT(M, K);                                          // M = K + 4G/3
  const double C11 = M, C12 = 0.5 * (3 * K - M), det = (C11 - C12) * (C11 + 2 * C12);
  const double S11 = (C11 + C12) / det, S12 = -C12 / det;
  const SuctionResult confined = suction_test(p, face_bit(kFaceZmax), LateralBoundary::kFixed);
  const SuctionResult membrane = suction_test(p, face_bit(kFaceZmax), LateralBoundary::kMembrane);
  const double ez_c = -confined.strain(2, 2), ez_m = -membrane.strain(2, 2);
  const double pred_c = confined.stress.z() / M;
  const double pred_m = S11 * membrane.stress.z() + S12 * (membrane.stress.x() + membrane.stress.y());
  EXPECT_NEAR(ez_c, pred_c, 0.05 * pred_c) << "M " << M << " Pa, stresses " << confined.stress.transpose();
  // The membranes press the sides with the fluid's pull on them: the sample is loaded on
  // all sides, as a taped cube whose water is under suction
  EXPECT_GT(membrane.stress.x(), 0.6 * kPc);
  EXPECT_NEAR(ez_m, pred_m, 0.05 * pred_m) << "C11 " << C11 << " Pa, C12 " << C12 << " Pa, stresses "
                                           << membrane.stress.transpose();
  EXPECT_NEAR(ez_m / ez_c, pred_m / pred_c, 0.07 * pred_m / pred_c);
}

TEST(SettlingCracks, BondsBrokenWhileSettlingCountInTheCumulativeCracks) {
  // Weak bonds in a heavy (density-scaled) packing break under their own weight before
  // the first pressure step; the first step's cumulative count includes them.
  drilos::test::SceneSettings sc;
  sc.cells_x = sc.cells_y = 3;
  sc.cells_z = 3;
  sc.seed = 5;
  const Packing p = drilos::test::fcc_packing(sc);
  SimulationSettings s;
  s.drainage.pc_steps = {100.0};
  s.materials[kMatrix].young_Pa = 1e6;
  s.materials[kMatrix].bond_strength_Pa = 1.0;  // 1 Pa × π (1e-4 m)² ≈ 3e-8 N < a grain's weight × 1e3
  s.dem.density_scaling = 1e3;
  s.equilibrium_max_steps = 20'000;
  s.permeability = s.tortuosity = s.section = false;
  const RunResult r = run_drainage(p, s);
  std::int64_t settled = 0;
  for (auto n : r.settle_cracks) settled += n;
  EXPECT_GT(settled, 0) << "the test needs bonds that break under the settling";
  std::int64_t cum = 0, fresh = 0;
  for (std::size_t m = 0; m < 4; ++m) {
    cum += r.steps.at(0).cracks_cum[m];
    fresh += r.steps.at(0).cracks_new[m];
    EXPECT_EQ(r.steps.at(0).cracks_cum[m], r.settle_cracks[m] + r.steps.at(0).cracks_new[m]) << m;
  }
  EXPECT_EQ(cum, settled + fresh);
}

// A grain of the bottom layer pushed through the floor (a sample as soft as E 1e5 Pa under
// ~8 kPa carries the suction on overlaps of more than a radius): the network box moves the
// floor plane below its centre, by 1 % of its radius, and the pore network of the packing
// builds, where with the wall's own plane it is refused; faces without a wall are not moved.
TEST(PoreNetworkBox, AGrainPushedThroughTheFloorLowersTheNetworkBottomBelowItsCentre) {
  auto pk = drilos::test::rsa_packing(300, 40e-6, 80e-6, 0.30, 5, 1);
  std::size_t low = 0;
  for (std::size_t i = 0; i < pk.position.size(); ++i)
    if (pk.position[i].z() < pk.position[low].z()) low = i;
  const double depth = 0.3 * pk.radius[low];
  pk.position[low].z() = pk.box_lo.z() - depth;
  pk.position[0].x() = pk.box_hi.x() + 1e-6;  // past the xmax face, which has no wall here
  Vec3 lo = pk.box_lo, hi = pk.box_hi;
  std::array<bool, 6> walled{};
  walled[4] = true;
  EXPECT_THROW(build_pore_network(pk.position, pk.radius, lo, hi), drilos::Error);
  const auto past = drilos::core::run::enclose_centres(pk.position, pk.radius, walled, lo, hi);
  EXPECT_EQ(past.count, 1);
  EXPECT_EQ(past.particle, static_cast<std::int64_t>(low));
  EXPECT_EQ(past.face, 4);
  EXPECT_NEAR(past.depth_m, depth, 1e-12);
  EXPECT_NEAR(lo.z(), pk.position[low].z() - 0.01 * pk.radius[low], 1e-15);
  EXPECT_EQ(hi.x(), pk.box_hi.x());  // no wall: left as it was
  // With the xmax face walled too, both move and the network of every centre builds
  walled[1] = true;
  const auto both = drilos::core::run::enclose_centres(pk.position, pk.radius, walled, lo, hi);
  EXPECT_EQ(both.count, 1);  // the floor was already below its centre
  EXPECT_EQ(both.face, 1);
  const PoreNetwork net = build_pore_network(pk.position, pk.radius, lo, hi);
  EXPECT_GT(net.n_pores(), 300);
}
