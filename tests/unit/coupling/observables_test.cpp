// Tests of the per-pressure-step observables against analytic and hand-worked values.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "drilos/core/observables.hpp"
#include "observables_scenes.hpp"

using namespace drilos::core;
using namespace drilos::core::scenes;
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

namespace {

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

}  // namespace

// =======================================================================================
// Laser line and strain
// =======================================================================================
TEST(LaserLine, HeightIsSphereCapProfileAndMissesAreLeftOut) {
  // Box x in [0, 1]; 5 points at 0.1, 0.3, ..., 0.9; sphere at x = 0.5, z = 0.5, r = 0.25
  const std::vector<Vec3> pos = {Vec3(0.5, 0.5, 0.5)};
  const std::vector<double> rad = {0.25};
  LaserLine line;
  laser_line(pos, rad, Vec3::Zero(), Vec3::Ones(), {.n_points = 5}, line);
  ASSERT_EQ(line.n_hits, 3);
  EXPECT_NEAR(line.coord[1], 0.3, 1e-15);
  EXPECT_NEAR(line.height[2], 0.75, 1e-15);                // top of the sphere
  EXPECT_NEAR(line.height[1], 0.5 + 0.15, 1e-15);          // √(0.25² − 0.2²) = 0.15
  EXPECT_NEAR(line.height[3], 0.65, 1e-15);
  EXPECT_TRUE(std::isnan(line.height[0]));
  EXPECT_NEAR(line.mean_height, (0.75 + 0.65 + 0.65) / 3.0, 1e-15);
  // Misses counted at the floor (z = 0): (0.75 + 0.65 + 0.65 + 0 + 0) / 5
  laser_line(pos, rad, Vec3::Zero(), Vec3::Ones(), {.n_points = 5, .misses_see_floor = true}, line);
  EXPECT_NEAR(line.mean_height, 2.05 / 5.0, 1e-15);
}

TEST(LaserLine, OffsetLineSeesTheLowerChordOfTheCap) {
  // Line at y = 0.65, sphere centre y = 0.5: dy = 0.15, cap top at x = 0.5: 0.5 + 0.2
  const std::vector<Vec3> pos = {Vec3(0.5, 0.5, 0.5)};
  const std::vector<double> rad = {0.25};
  LaserLine line;
  laser_line(pos, rad, Vec3::Zero(), Vec3::Ones(), {.n_points = 5, .offset = 0.65}, line);
  EXPECT_EQ(line.n_hits, 1);  // at x = 0.3: 0.2² + 0.15² = 0.0625 = r², tangent: no hit
  EXPECT_NEAR(line.height[2], 0.7, 1e-15);
}

TEST(LaserLine, HighestSphereWinsAndLineAlongYUsesXOffset) {
  // Two spheres under the point x = 0.5 along a y-line at x = 0.5: the higher top wins
  const std::vector<Vec3> pos = {Vec3(0.5, 0.5, 0.3), Vec3(0.5, 0.5, 0.4)};
  const std::vector<double> rad = {0.3, 0.1};
  LaserLine line;
  laser_line(pos, rad, Vec3::Zero(), Vec3::Ones(), {.n_points = 5, .axis = 1}, line);
  EXPECT_NEAR(line.height[2], 0.6, 1e-15);  // max(0.3 + 0.3, 0.4 + 0.1)
}

TEST(LaserLine, NoSphereUnderTheLineIsAnError) {
  const std::vector<Vec3> pos = {Vec3(0.5, 0.1, 0.5)};
  const std::vector<double> rad = {0.05};
  LaserLine line;
  EXPECT_THROW(laser_line(pos, rad, Vec3::Zero(), Vec3::Ones(), {}, line), drilos::Error);
  EXPECT_THROW(laser_line(pos, rad, Vec3::Zero(), Vec3::Ones(), {.axis = 2}, line), drilos::Error);
}

TEST(LaserLine, RigidLoweringBySettlementGivesStrainDeltaOverH0) {
  // A row of touching spheres along x (r = 0.5 mm) on the floor, then the whole row lowered
  // by 0.3 mm (rigid settlement): every height drops by 0.3 mm exactly
  const double r = 0.5e-3;
  std::vector<Vec3> pos;
  std::vector<double> rad;
  for (int i = 0; i < 10; ++i) {
    pos.emplace_back((2 * i + 1) * r, 5.0e-3, 9.5e-3);
    rad.push_back(r);
  }
  const Vec3 lo = Vec3::Zero(), hi(10.0e-3, 10.0e-3, 10.0e-3);
  LaserLine line;
  laser_line(pos, rad, lo, hi, {}, line);
  ASSERT_EQ(line.n_hits, 640);
  const double h0 = line.mean_height;
  // mean of z + √(r² − dx²) over a full row = zc + (π/4) r (mean of a semicircle), to O(1/n²)
  EXPECT_NEAR(h0, 9.5e-3 + kPi / 4.0 * r, 1e-3 * r);
  for (Vec3& p : pos) p.z() -= 0.3e-3;
  laser_line(pos, rad, lo, hi, {}, line);
  EXPECT_NEAR(h0 - line.mean_height, 0.3e-3, 1e-15);
  EXPECT_NEAR(engineering_strain(line.mean_height, h0), 0.3e-3 / h0, 1e-14);
  EXPECT_GT(engineering_strain(line.mean_height, h0), 0.0);  // shrinkage is positive
}

TEST(Strain, TrueStrainIsLogOnePlusEngineeringStrain) {
  // h0 = 10 mm, h = 9.7 mm: e = 0.03, ε = ln 1.03 = 0.0295588022415444
  EXPECT_NEAR(engineering_strain(9.7e-3, 10e-3), 0.03, 1e-15);
  EXPECT_NEAR(true_strain(9.7e-3, 10e-3), 0.030459207484708574, 1e-15);  // ln(10/9.7)
  EXPECT_DOUBLE_EQ(true_strain(10e-3, 10e-3), 0.0);
}

// =======================================================================================
// Porosity
// =======================================================================================
TEST(Porosity, SphereCutByFacesKeepsHalfQuarterAndEighth) {
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
  const double r = 0.2, v = sphere_volume(r);
  EXPECT_NEAR(sphere_volume_in_box(Vec3(0.5, 0.5, 0.5), r, lo, hi), v, 1e-15);
  EXPECT_NEAR(sphere_volume_in_box(Vec3(0.5, 0.5, 0.0), r, lo, hi), v / 2, 1e-15);  // face
  EXPECT_NEAR(sphere_volume_in_box(Vec3(0.0, 0.5, 0.0), r, lo, hi), v / 4, 1e-12 * v);  // edge
  EXPECT_NEAR(sphere_volume_in_box(Vec3(1.0, 1.0, 0.0), r, lo, hi), v / 8, 1e-12 * v);  // corner
  EXPECT_EQ(sphere_volume_in_box(Vec3(1.3, 0.5, 0.5), r, lo, hi), 0.0);
}

TEST(Porosity, SphereThroughTwoOppositeFacesIsSphereMinusTwoCaps) {
  // Slab 0 ≤ z ≤ 0.3, sphere r = 0.25 at z = 0.12: caps of height 0.13 (bottom), 0.07 (top)
  const Vec3 lo(-1, -1, 0), hi(1, 1, 0.3);
  const double r = 0.25;
  auto cap = [r](double h) { return kPi * h * h * (3 * r - h) / 3; };
  const double exact = sphere_volume(r) - cap(0.13) - cap(0.07);
  EXPECT_NEAR(sphere_volume_in_box(Vec3(0.1, 0.2, 0.12), r, lo, hi), exact, 1e-10 * exact);
}

TEST(Porosity, SphereAcrossAnEdgeMatchesMonteCarlo) {
  // Centre at 0.05 from x = 0 and 0.12 from y = 0: compare with 2e6 uniform samples
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Ones(), c(0.05, 0.12, 0.5);
  const double r = 0.2;
  drilos::Rng rng(7);
  const int n = 2000000;
  int inside = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 p(rng.uniform(-r, r), rng.uniform(-r, r), rng.uniform(-r, r));
    if (p.squaredNorm() < r * r && c.x() + p.x() > 0 && c.y() + p.y() > 0) ++inside;
  }
  const double mc = 8 * r * r * r * inside / n;
  const double sigma = 8 * r * r * r * std::sqrt(0.5 * 0.5 / n);
  EXPECT_NEAR(sphere_volume_in_box(c, r, lo, hi), mc, 4 * sigma);
}

TEST(Porosity, QuadratureAgreesWithClosedFormForOneFace) {
  // Same sphere, one face cut: closed form vs the multi-face quadrature (a far second face
  // at distance r − 1e-9 forces the quadrature path with a negligible extra cap)
  const double r = 0.2, d = 0.07;
  const Vec3 c(0.5, 0.5, d);
  const double one_face = sphere_volume_in_box(c, r, Vec3::Zero(), Vec3::Ones());
  const double two_face = sphere_volume_in_box(c, r, Vec3::Zero(), Vec3(0.5 + r - 1e-9, 1, 1));
  EXPECT_NEAR(one_face, two_face, 1e-9 * one_face);
}

TEST(Porosity, EdgeQuadratureSatisfiesTheReflectionIdentityToRoundoff) {
  // For the quadrant x > 0, y > 0: V(c = (d1, d2)) + V(c = (−d1, d2)) = V(half space y > 0
  // at d2), the one-face closed form. Both left terms go through the quadrature.
  const double r = 0.2;
  const Vec3 lo(0, 0, -1), hi(5, 5, 1);
  auto cap = [r](double h) { return kPi * h * h * (3 * r - h) / 3; };
  for (double d1 : {0.03, 0.11, 0.19})
    for (double d2 : {0.02, 0.1, 0.15}) {
      const double sum = sphere_volume_in_box(Vec3(d1, d2, 0), r, lo, hi) +
                         sphere_volume_in_box(Vec3(-d1, d2, 0), r, lo, hi);
      const double half = sphere_volume(r) - cap(r - d2);
      EXPECT_NEAR(sum, half, 1e-12 * half) << d1 << " " << d2;
    }
}

TEST(Porosity, SimpleCubicLatticeClippedAtFacesIsOneMinusPiOverSix) {
  // Spheres r = a/2 on every lattice node of [0, 4a]³, nodes on faces, edges and corners:
  // the clipped parts add up to 4³ whole spheres, φ = 1 − π/6 exactly
  const double a = 1.0e-3;
  std::vector<Vec3> pos;
  std::vector<double> rad;
  for (int k = 0; k <= 4; ++k)
    for (int j = 0; j <= 4; ++j)
      for (int i = 0; i <= 4; ++i) {
        pos.emplace_back(i * a, j * a, k * a);
        rad.push_back(0.5 * a);
      }
  const auto res = porosity_in_box(pos, rad, Vec3::Zero(), Vec3::Constant(4 * a));
  EXPECT_NEAR(res.porosity, 1.0 - kPi / 6.0, 1e-10);
  EXPECT_NEAR(res.bulk_density, 2640.0 * kPi / 6.0, 1e-6);
  // Sub-box [a, 3a]³: 2³ cells, same porosity
  const auto sub = porosity_in_box(pos, rad, Vec3::Constant(a), Vec3::Constant(3 * a));
  EXPECT_NEAR(sub.porosity, 1.0 - kPi / 6.0, 1e-10);
  EXPECT_NEAR(sub.box_volume, 8 * a * a * a, 1e-20);
}

// =======================================================================================
// Cracks and speeds
// =======================================================================================
namespace {
// The DEM's record layout (dem.hpp): mode enum, material, area_m2, and more fields
enum class CrackMode : std::uint8_t { kTensile = 0, kShear = 1 };
struct CrackRecord {
  double time_s = 0.0;
  std::int64_t step = 0;
  std::int32_t stage = 0;
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::Zero();
  CrackMode mode = CrackMode::kTensile;
  double area_m2 = 0.0;
  std::int32_t material = 0;
};
// Another module's record: its own enum and a field named `area`
enum class BreakMode : std::uint8_t { kTension, kShear };
struct ForeignBreak {
  BreakMode mode;
  std::int32_t material;
  double area;
};
}  // namespace

TEST(CrackTally, CountsNewAndCumulativeByModeAndMaterial) {
  std::vector<CrackRecord> rec;
  auto add = [&](CrackMode m, int mat, double a) {
    CrackRecord r;
    r.mode = m;
    r.material = mat;
    r.area_m2 = a;
    rec.push_back(r);
  };
  add(CrackMode::kTensile, 0, 1e-9);
  add(CrackMode::kTensile, 0, 2e-9);
  add(CrackMode::kShear, 1, 4e-9);
  CrackTally tally;
  tally.update(rec);
  EXPECT_EQ(tally.step.count[0][0], 2);
  EXPECT_EQ(tally.step.count[1][1], 1);
  EXPECT_EQ(tally.step.total(), 3);
  EXPECT_NEAR(tally.step.area, 7e-9, 1e-15 * 7e-9);
  // Next pressure step: two more, one tensile coating, one shear matrix
  add(CrackMode::kTensile, 1, 8e-9);
  add(CrackMode::kShear, 0, 16e-9);
  tally.update(rec);
  EXPECT_EQ(tally.step.total(), 2);
  EXPECT_EQ(tally.step.count[0][1], 1);
  EXPECT_EQ(tally.step.count[1][0], 1);
  EXPECT_NEAR(tally.step.area, 24e-9, 1e-15 * 24e-9);
  EXPECT_EQ(tally.cumulative.total(), 5);
  EXPECT_EQ(tally.cumulative.by_mode(0), 3);
  EXPECT_EQ(tally.cumulative.by_material(1), 2);
  EXPECT_NEAR(tally.cumulative.area, 31e-9, 1e-15 * 31e-9);
  // No new records: the step counts are zero, the cumulative ones unchanged
  tally.update(rec);
  EXPECT_EQ(tally.step.total(), 0);
  EXPECT_EQ(tally.cumulative.total(), 5);
}

TEST(CrackTally, AcceptsAnyRecordWithModeMaterialArea) {
  const std::vector<ForeignBreak> rec = {{BreakMode::kShear, 0, 1.0}, {BreakMode::kTension, 1, 2.0}};
  CrackTally tally;
  tally.update(rec);
  EXPECT_EQ(tally.cumulative.count[1][0], 1);
  EXPECT_EQ(tally.cumulative.count[0][1], 1);
  EXPECT_DOUBLE_EQ(tally.cumulative.area, 3.0);
}

TEST(SpeedStats, MeanAndSpreadOfSpeedsOverSamples) {
  // Speeds 1, 2 (first sample) then 3, 4: mean 2.5, population deviation √1.25
  const std::vector<Vec3> v1 = {Vec3(1, 0, 0), Vec3(0, 0, -2)};
  const std::vector<Vec3> v2 = {Vec3(0, 3, 0), Vec3(0, 0, 4)};
  SpeedStats s;
  s.add(v1);
  s.add(v2);
  EXPECT_EQ(s.n, 4);
  EXPECT_NEAR(s.mean, 2.5, 1e-15);
  EXPECT_NEAR(s.stddev(), std::sqrt(1.25), 1e-15);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  s.clear();
  EXPECT_EQ(s.n, 0);
}

// =======================================================================================
// Permeability
// =======================================================================================
TEST(Permeability, BundleOfParallelTubesMatchesPoiseuille) {
  // 4 separate chains of 6 pores along x (spacing a), throats r: k = N π r⁴ / (8 A)
  const double a = 1e-4, r = 2e-5, len = 5 * a;
  const Vec3 lo = Vec3::Zero(), hi(len, 4e-4, 4e-4);
  TestNet net;
  for (int c = 0; c < 4; ++c) {
    const double y = (c % 2 + 0.5) * 2e-4, z = (c / 2 + 0.5) * 2e-4;
    int prev = -1;
    for (int i = 0; i < 6; ++i) {
      const Vec3 p(i * a, y, z);
      const int id = net.add_pore(p, faces_of(p, lo, hi));
      if (prev >= 0) net.add_throat(prev, id, r);
      prev = id;
    }
  }
  const std::vector<std::uint8_t> open(net.centre.size(), 1);
  PermeabilityWorkspaceHandle ws;
  const auto fx = directional_permeability(net.graph(), open, 0, lo, hi, {}, ws);
  const double k_exact = 4 * kPi * std::pow(r, 4) / (8 * 4e-4 * 4e-4);
  ASSERT_TRUE(fx.percolating);
  EXPECT_NEAR(fx.permeability, k_exact, 1e-12 * k_exact);
  EXPECT_NEAR(fx.inflow, fx.outflow, 1e-12 * fx.inflow);
  EXPECT_EQ(fx.n_unknowns, 16);
  // Across the tubes nothing flows
  const auto fy = directional_permeability(net.graph(), open, 1, lo, hi, {}, ws);
  EXPECT_FALSE(fy.percolating);
  EXPECT_EQ(fy.permeability, 0.0);
  // Void-area form with A = π r² is the same conductance
  const auto fv = directional_permeability(
      net.graph(), open, 0, lo, hi, {.conductance = Conductance::kVoidAreaPoiseuille}, ws);
  EXPECT_NEAR(fv.permeability, k_exact, 1e-12 * k_exact);
}

TEST(Permeability, CubicLatticeIsIsotropicWithHandValue) {
  // n³ lattice, spacing a, face pores on the faces: k = n² π r⁴ / (8 (n − 1)² a²) each axis
  const int n = 6;
  const double a = 1e-4, r = 1e-5;
  const TestNet net = cubic_lattice(n, a, r);
  const std::vector<std::uint8_t> open(net.centre.size(), 1);
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant((n - 1) * a);
  const double k_exact = n * n * kPi * std::pow(r, 4) / (8.0 * (n - 1) * (n - 1) * a * a);
  PermeabilityWorkspaceHandle ws;
  for (int axis = 0; axis < 3; ++axis) {
    for (FlowSolver solver : {FlowSolver::kCholesky, FlowSolver::kConjugateGradient}) {
      const auto f = directional_permeability(net.graph(), open, axis, lo, hi,
                                              {.solver = solver}, ws);
      EXPECT_NEAR(f.permeability, k_exact, 1e-9 * k_exact) << "axis " << axis;
      EXPECT_NEAR(f.inflow, f.outflow, 1e-10 * f.inflow);
      EXPECT_LT(f.residual, 1e-10);
    }
  }
}

TEST(Permeability, WheatstoneBridgeMatchesHandSolution) {
  // Inlet A, outlet D, interior B, C; g_AB = g_CD = g0, g_AC = g_BD = 2 g0, g_BC = g0.
  // Hand solution: p_B = 0.4 ΔP, p_C = 0.6 ΔP, Q = 1.4 g0 ΔP.
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
  TestNet net;
  const int A = net.add_pore(Vec3(0, 0.5, 0.5), face_bit(kFaceXmin));
  const int B = net.add_pore(Vec3(0.5, 0, 0.5), face_bit(kFaceYmin));
  const int C = net.add_pore(Vec3(0.5, 1, 0.5), face_bit(kFaceYmax));
  const int D = net.add_pore(Vec3(1, 0.5, 0.5), face_bit(kFaceXmax));
  const double r0 = 1e-3, q4 = std::pow(2.0, 0.25), q8 = std::pow(2.0, 0.125);
  net.add_throat(A, B, r0);       // L = √0.5
  net.add_throat(A, C, r0 * q4);  // 2 g0
  net.add_throat(B, D, r0 * q4);  // 2 g0
  net.add_throat(C, D, r0);
  net.add_throat(B, C, r0 * q8);  // L = 1, r⁴ = r0⁴ / √0.5: g0
  const double mu = 1e-3, g0 = kPi * std::pow(r0, 4) / (8 * mu * std::sqrt(0.5));
  std::vector<std::uint8_t> open(4, 1);
  PermeabilityWorkspaceHandle ws;
  const auto f = directional_permeability(net.graph(), open, 0, lo, hi, {.pressure_drop = 10.0}, ws);
  EXPECT_NEAR(f.inflow, 1.4 * g0 * 10.0, 1e-12 * f.inflow);
  EXPECT_NEAR(f.permeability, 1.4 * g0 * mu, 1e-12 * f.permeability);  // L_box = A = 1
  // Only water-filled pores: B drained, the path A–C–D is 2 g0 in series with g0 = 2/3 g0
  open[B] = 0;
  const auto fw = directional_permeability(net.graph(), open, 0, lo, hi, {}, ws);
  EXPECT_NEAR(fw.inflow, 2.0 / 3.0 * g0, 1e-12 * fw.inflow);
  // B and C drained: no water path joins the faces
  open[C] = 0;
  const auto fn = directional_permeability(net.graph(), open, 0, lo, hi, {}, ws);
  EXPECT_FALSE(fn.percolating);
  EXPECT_EQ(fn.permeability, 0.0);
}

TEST(Permeability, RandomNetworkConservesMassAndSolversAgree) {
  // 800 random pores, throats to the 6 nearest neighbours, radii over two decades, 25 % air
  drilos::Rng rng(11);
  const Vec3 lo = Vec3::Zero(), hi(1e-3, 1e-3, 1e-3);
  TestNet net;
  const int n = 800;
  for (int i = 0; i < n; ++i) {
    Vec3 c(rng.uniform(0, 1e-3), rng.uniform(0, 1e-3), rng.uniform(0, 1e-3));
    net.add_pore(c, faces_of(c, lo, hi, 0.08e-3));
  }
  for (int i = 0; i < n; ++i) {
    std::vector<std::pair<double, int>> d;
    for (int j = 0; j < n; ++j)
      if (j != i) d.emplace_back((net.centre[i] - net.centre[j]).norm(), j);
    std::partial_sort(d.begin(), d.begin() + 6, d.end());
    for (int q = 0; q < 6; ++q)
      if (i < d[q].second) net.add_throat(i, d[q].second, std::pow(10.0, rng.uniform(-6.5, -4.5)));
  }
  std::vector<std::uint8_t> open(n);
  for (auto& o : open) o = rng.uniform() > 0.25;
  PermeabilityWorkspaceHandle ws;
  for (int axis = 0; axis < 3; ++axis) {
    const auto fc = directional_permeability(net.graph(), open, axis, lo, hi,
                                             {.solver = FlowSolver::kCholesky}, ws);
    ASSERT_TRUE(fc.percolating) << "axis " << axis;
    EXPECT_GT(fc.permeability, 0.0);
    EXPECT_NEAR(fc.inflow, fc.outflow, 1e-10 * fc.inflow) << "axis " << axis;
    const auto fg = directional_permeability(net.graph(), open, axis, lo, hi,
                                             {.solver = FlowSolver::kConjugateGradient}, ws);
    EXPECT_NEAR(fg.permeability, fc.permeability, 1e-7 * fc.permeability);
    EXPECT_LT(fg.imbalance, 1e-9);
    EXPECT_GT(fg.iterations, 0);
    // Same call again with the reused workspace: bit-identical
    const auto again = directional_permeability(net.graph(), open, axis, lo, hi,
                                                {.solver = FlowSolver::kCholesky}, ws);
    EXPECT_EQ(again.permeability, fc.permeability);
  }
}

TEST(Permeability, MultigridCgMatchesCholeskyOnAHighContrastLattice) {
  // 16³ jittered lattice, throat radii over two decades (conductance contrast 10⁸), 20 % air:
  // several AMG levels; same k as the direct solve, mass conserved, few iterations
  const TestNet net = cubic_lattice(16, 1e-4, 1e-4, 0.3, 2.0, 21);
  std::vector<std::uint8_t> open(net.centre.size());
  drilos::Rng rng(4);
  for (auto& o : open) o = rng.uniform() > 0.2;
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant(15e-4);
  PermeabilityWorkspaceHandle ws;
  const auto fc = directional_permeability(net.graph(), open, 0, lo, hi,
                                           {.solver = FlowSolver::kCholesky}, ws);
  const auto fg = directional_permeability(net.graph(), open, 0, lo, hi,
                                           {.solver = FlowSolver::kConjugateGradient}, ws);
  ASSERT_GT(fc.n_unknowns, 2000);
  EXPECT_LT(fc.imbalance, 1e-10);
  EXPECT_NEAR(fg.permeability, fc.permeability, 1e-8 * fc.permeability);
  EXPECT_LT(fg.imbalance, 1e-9);
  EXPECT_LT(fg.iterations, 100);
}

TEST(FlowGraph, BadIndicesAndSizesAreErrors) {
  TestNet net;
  net.add_pore(Vec3::Zero());
  net.add_pore(Vec3::Ones());
  net.add_throat(0, 2, 1e-6);
  EXPECT_THROW(validate(net.graph()), drilos::Error);
  net.throat_pores[0][1] = 1;
  EXPECT_NO_THROW(validate(net.graph()));
  net.faces.pop_back();
  EXPECT_THROW(validate(net.graph()), drilos::Error);
}

// =======================================================================================
// Tortuosity
// =======================================================================================
TEST(Tortuosity, StraightChainIsOne) {
  const Vec3 lo = Vec3::Zero(), hi(1, 1, 4);
  TestNet net;
  for (int k = 0; k < 5; ++k) {
    const Vec3 c(0.5, 0.5, k);
    net.add_pore(c, faces_of(c, lo, hi));
    if (k > 0) net.add_throat(k - 1, k, 0.1);
  }
  TortuosityWorkspace ws;
  const auto t = geometric_tortuosity(net.graph(), {}, 2, lo, hi, ws);
  ASSERT_TRUE(t.connected);
  EXPECT_NEAR(t.tortuosity, 1.0, 1e-15);
  EXPECT_EQ(t.n_path_pores, 5);
}

TEST(Tortuosity, ZigZagChainWithFaceOffsetsMatchesHandValue) {
  // Pores at z = 0.2, 1, 2, 3, 3.8 alternating x = 0, 1, box height 4: path
  // 0.2 (entry) + 2 √(1 + 0.8²) + 2 √2 + 0.2 (exit), τ = path / 4
  const Vec3 lo(-1, -1, 0), hi(2, 2, 4);
  const std::vector<double> zs = {3.8, 3, 2, 1, 0.2};
  TestNet net;
  for (int k = 0; k < 5; ++k) {
    const std::uint8_t f = k == 0 ? face_bit(kFaceZmax) : (k == 4 ? face_bit(kFaceZmin) : 0);
    net.add_pore(Vec3(k % 2, 0, zs[k]), f);
    if (k > 0) net.add_throat(k - 1, k, 0.1);
  }
  TortuosityWorkspace ws;
  const auto t = geometric_tortuosity(net.graph(), {}, 2, lo, hi, ws);
  const double path = 0.4 + 2 * std::sqrt(1 + 0.64) + 2 * std::sqrt(2.0);
  EXPECT_NEAR(t.path_length, path, 1e-14);
  EXPECT_NEAR(t.tortuosity, path / 4, 1e-15);
}

TEST(Tortuosity, PicksTheShortestRouteAndRespectsTheOpenMask) {
  // Top pore T (z = 2) → bottom B (z = 0) via M1 (x = 0.5, z = 1) or M2 (x = 2, z = 1)
  const Vec3 lo(-3, -3, 0), hi(3, 3, 2);
  TestNet net;
  const int T = net.add_pore(Vec3(0, 0, 2), face_bit(kFaceZmax));
  const int M1 = net.add_pore(Vec3(0.5, 0, 1));
  const int M2 = net.add_pore(Vec3(2, 0, 1));
  const int Bt = net.add_pore(Vec3(0, 0, 0), face_bit(kFaceZmin));
  net.add_throat(T, M1, 1);
  net.add_throat(M1, Bt, 1);
  net.add_throat(T, M2, 1);
  net.add_throat(M2, Bt, 1);
  TortuosityWorkspace ws;
  const auto t = geometric_tortuosity(net.graph(), {}, 2, lo, hi, ws);
  EXPECT_NEAR(t.tortuosity, 2 * std::sqrt(1.25) / 2, 1e-15);
  std::vector<std::uint8_t> open = {1, 0, 1, 1};
  const auto t2 = geometric_tortuosity(net.graph(), open, 2, lo, hi, ws);
  EXPECT_NEAR(t2.tortuosity, 2 * std::sqrt(5.0) / 2, 1e-15);
  open[2] = 0;
  const auto t3 = geometric_tortuosity(net.graph(), open, 2, lo, hi, ws);
  EXPECT_FALSE(t3.connected);
  EXPECT_TRUE(std::isnan(t3.tortuosity));
}

TEST(Tortuosity, MeanOverBottomPoresOfTheLattice) {
  // Cubic lattice: every bottom pore is reached straight down: τ = mean τ = 1
  const TestNet net = cubic_lattice(5, 1.0, 0.1);
  TortuosityWorkspace ws;
  const auto t = geometric_tortuosity(net.graph(), {}, 2, Vec3::Zero(), Vec3::Constant(4), ws);
  EXPECT_NEAR(t.tortuosity, 1.0, 1e-15);
  EXPECT_NEAR(t.mean_tortuosity, 1.0, 1e-15);
}

// =======================================================================================
// Inter-aggregate section area
// =======================================================================================
TEST(SectionArea, OneSphereLeavesBoxMinusDiscAndConvergesWithPixelSize) {
  // Box 2 × 2 mm, sphere r = 0.5 mm centred 0.3 mm above the plane: disc ρ² = r² − 0.3²
  const std::vector<Vec3> pos = {Vec3(1.0e-3, 1.0e-3, 1.3e-3)};
  const std::vector<double> rad = {0.5e-3};
  const Vec3 lo = Vec3::Zero(), hi(2e-3, 2e-3, 2e-3);
  const double disc = kPi * (0.25e-6 - 0.09e-6);
  const double exact = 4e-6 - disc;
  SectionWorkspace ws;
  double prev_err = 1.0;
  for (double px : {12e-6, 3e-6}) {
    const auto s = section_pore_area(pos, rad, {}, {}, lo, hi, {.z = 1e-3, .pixel = px}, ws);
    const double err = std::abs(s.pore_area - exact);
    std::printf("pixel %.0f um: pore area error %.3g of the disc area\n", px * 1e6, err / disc);
    EXPECT_LT(err, 0.5 * px / 0.4e-3 * disc) << "pixel " << px;  // ≪ perimeter × pixel
    EXPECT_LT(err, prev_err);
    prev_err = err;
    EXPECT_DOUBLE_EQ(s.inter_area, s.pore_area);  // no aggregate labels: all inter
    EXPECT_NEAR(s.pore_area + s.solid_area, 4e-6, 1e-18);
  }
}

TEST(SectionArea, RingAggregateEnclosesIntraPoresInsideItsHull) {
  // Aggregate 0: 8 discs of radius ρ on a circle of radius D. Its hull is the octagon of
  // circumradius D grown by ρ: A = (n/2) D² sin(2π/n) + 2 n D sin(π/n) ρ + π ρ².
  // Aggregate 1: one disc far away (its hull is the disc: no intra pore).
  const double D = 0.4e-3, rho = 0.1e-3, z = 1e-3;
  std::vector<Vec3> pos;
  std::vector<double> rad;
  std::vector<std::int32_t> agg, mat;
  for (int q = 0; q < 8; ++q) {
    const double phi = 2 * kPi * q / 8;
    pos.emplace_back(1e-3 + D * std::cos(phi), 1e-3 + D * std::sin(phi), z);
    rad.push_back(rho);
    agg.push_back(0);
    mat.push_back(0);
  }
  pos.emplace_back(2.5e-3, 2.5e-3, z);
  rad.push_back(0.2e-3);
  agg.push_back(1);
  mat.push_back(0);
  const Vec3 lo = Vec3::Zero(), hi(3e-3, 3e-3, 2e-3);
  const double hull = 4 * D * D * std::sin(kPi / 4) + 16 * D * std::sin(kPi / 8) * rho + kPi * rho * rho;
  const double solid = 8 * kPi * rho * rho + kPi * 0.04e-6;
  SectionWorkspace ws;
  const auto s = section_pore_area(pos, rad, agg, mat, lo, hi, {.z = z}, ws);
  EXPECT_NEAR(s.solid_area, solid, 3e-3 * solid);
  EXPECT_NEAR(s.intra_area, hull - 8 * kPi * rho * rho, 5e-3 * hull);
  EXPECT_NEAR(s.inter_area, 9e-6 - hull - kPi * 0.04e-6, 2e-3 * s.inter_area);
  EXPECT_NEAR(s.inter_area + s.intra_area + s.solid_area, 9e-6, 1e-18);
}

TEST(SectionArea, CoatingIsOnePseudoAggregateLooseMatrixPrimariesAreNot) {
  // Two coating discs (aggregate −1, material 1) 0.6 mm apart, ρ = 0.1 mm: the hull is a
  // stadium of area 2ρ·0.6 mm + πρ². Two loose matrix discs form no hull.
  const double rho = 0.1e-3, z = 0.5e-3;
  const std::vector<Vec3> pos = {Vec3(0.5e-3, 0.5e-3, z), Vec3(1.1e-3, 0.5e-3, z),
                                 Vec3(0.5e-3, 1.5e-3, z), Vec3(1.1e-3, 1.5e-3, z)};
  const std::vector<double> rad(4, rho);
  const std::vector<std::int32_t> agg(4, -1), mat = {1, 1, 0, 0};
  const Vec3 lo = Vec3::Zero(), hi(2e-3, 2e-3, 1e-3);
  SectionWorkspace ws;
  const auto s = section_pore_area(pos, rad, agg, mat, lo, hi, {.z = z}, ws);
  const double stadium = 2 * rho * 0.6e-3 + kPi * rho * rho;
  EXPECT_NEAR(s.intra_area, stadium - 2 * kPi * rho * rho, 1e-2 * (stadium - 2 * kPi * rho * rho));
  EXPECT_NEAR(s.inter_area, 4e-6 - stadium - 2 * kPi * rho * rho, 2e-3 * s.inter_area);
}

// =======================================================================================
// Throat radius distribution
// =======================================================================================
TEST(ThroatDistribution, PaperClassesWithTheirBoundaries) {
  const std::vector<double> r = {2e-4, 1e-4, 5e-5, 1e-5, 2e-6, 1.3e-6, 1e-7, 3e-3, 0.0};
  EXPECT_EQ(throat_class(2e-4), 0);
  EXPECT_EQ(throat_class(1e-4), 1);    // P2 includes its upper bound 1e-4
  EXPECT_EQ(throat_class(1.3e-6), 3);  // P4 includes 1.3e-6
  const auto d = throat_distribution(r);
  EXPECT_EQ(d.class_count[0], 2);  // 2e-4, 3e-3
  EXPECT_EQ(d.class_count[1], 2);  // 1e-4, 5e-5
  EXPECT_EQ(d.class_count[2], 2);  // 1e-5, 2e-6
  EXPECT_EQ(d.class_count[3], 2);  // 1.3e-6, 1e-7
  EXPECT_DOUBLE_EQ(d.class_fraction[0], 0.25);
  // Log bins 1e-7..1e-3, 10 per decade: 1e-7 is in bin 0, 1e-5 in bin 20, 3e-3 overflows
  EXPECT_EQ(d.bin_count[0], 1);
  EXPECT_EQ(d.bin_count[20], 1);
  EXPECT_EQ(d.bin_count[30], 1);  // 1e-4
  EXPECT_EQ(d.overflow, 1);
  EXPECT_EQ(d.underflow, 0);
  std::int64_t total = d.underflow + d.overflow;
  for (auto c : d.bin_count) total += c;
  EXPECT_EQ(total, d.n_open);
  EXPECT_EQ(d.n_open, 8);
  EXPECT_EQ(d.n_closed, 1);  // radius 0: a closed throat, in no class
  EXPECT_NEAR(d.bin_edges[10], 1e-6, 1e-20);
}

// =======================================================================================
// ParaView output
// =======================================================================================
TEST(VtkOutput, WrittenParticleFileHasTheDeclaredStructureAndExactValues) {
  const fs::path path = fs::temp_directory_path() / "drilos_obs_test_particles.vtp";
  const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(1e-3, 2e-3, 3e-3), Vec3(0.1, 0.2, 0.3)};
  const std::vector<double> rad = {1e-5, 2.5e-5, 0.1};
  const std::vector<Vec3> vel = {Vec3(1, 2, 3), Vec3(-1, 0, 0), Vec3(1e-9, 0, 0)};
  const std::vector<std::int32_t> broken = {0, 3, 1};
  write_particles_vtp(path.string(), {.position = pos, .radius = rad, .displacement = {},
                                      .velocity = vel, .force = {}, .broken_bonds = broken});
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_NE(text.find("<VTKFile type=\"PolyData\""), std::string::npos);
  EXPECT_NE(text.find("NumberOfPoints=\"3\""), std::string::npos);
  // Each DataArray: name, components and the number of values it holds
  const std::regex arr(
      "<DataArray type=\"(\\w+)\"(?: Name=\"(\\w+)\")? (?:NumberOfComponents=\"(\\d)\" )?format=\"ascii\">\\n([^<]*)\\n</DataArray>");
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), arr); it != std::sregex_iterator(); ++it) {
    names.push_back((*it)[2].matched ? (*it)[2].str() : "points");
    std::istringstream vs((*it)[4].str());
    std::vector<double> v;
    for (double x; vs >> x;) v.push_back(x);
    values.push_back(v);
  }
  ASSERT_EQ(names, (std::vector<std::string>{"radius", "velocity", "broken_bonds", "points",
                                             "connectivity", "offsets"}));
  EXPECT_EQ(values[0], rad);
  ASSERT_EQ(values[1].size(), 9u);
  EXPECT_EQ(values[1][8], 0.0);
  EXPECT_EQ(values[1][6], 1e-9);
  EXPECT_EQ(values[2], (std::vector<double>{0, 3, 1}));
  ASSERT_EQ(values[3].size(), 9u);
  EXPECT_EQ(values[3][4], 2e-3);
  EXPECT_EQ(values[5], (std::vector<double>{1, 2, 3}));
  fs::remove(path);
}

TEST(VtkOutput, MismatchedArrayIsAnErrorAndLeavesNoFile) {
  const fs::path path = fs::temp_directory_path() / "drilos_obs_test_bad.vtp";
  fs::remove(path);
  const std::vector<Vec3> c = {Vec3::Zero(), Vec3::Ones()};
  const std::vector<double> vol = {1.0};
  const std::vector<std::uint8_t> phase = {0, 1};
  EXPECT_THROW(write_pores_vtp(path.string(), c, vol, phase), drilos::Error);
  EXPECT_FALSE(fs::exists(path));
  const std::vector<double> vol2 = {1.0, 2.0};
  write_pores_vtp(path.string(), c, vol2, phase);
  EXPECT_TRUE(fs::exists(path));
  fs::remove(path);
}
