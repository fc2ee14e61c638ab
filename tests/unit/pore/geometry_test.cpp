// Pore and throat geometry primitives against analytic values and independent searches.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "drilos/base/random.hpp"
#include "drilos/core/pore_network.hpp"

using drilos::core::Vec3;
namespace pg = drilos::core::pore_geometry;

namespace {
// Independent solution of the tangency conditions |x - c_i| - r_i - rho = 0 by Newton's
// method on (x, rho) from the centroid (N = 3: x restricted to the plane of the centres).
template <std::size_t N>
double newton_tangent(const std::array<Vec3, N>& c, const std::array<double, N>& r) {
  const Vec3 e1 = (c[1] - c[0]).normalized();
  const Vec3 e2 = (c[2] - c[0] - (c[2] - c[0]).dot(e1) * e1).normalized();
  const Vec3 e3 = e1.cross(e2);
  constexpr int D = static_cast<int>(N) - 1;  // number of coordinates
  using VecD = Eigen::Matrix<double, D + 1, 1>;
  VecD z = VecD::Zero();
  Vec3 g = Vec3::Zero();
  for (const auto& ci : c) g += ci / static_cast<double>(N);
  auto point = [&](const VecD& v) {
    Vec3 x = g + v[0] * e1 + v[1] * e2;
    if constexpr (D == 3) x += v[2] * e3;
    return x;
  };
  for (int it = 0; it < 100; ++it) {
    VecD F;
    Eigen::Matrix<double, D + 1, D + 1> J;
    const Vec3 x = point(z);
    for (std::size_t i = 0; i < N; ++i) {
      const Vec3 u = (x - c[i]).normalized();
      F[i] = (x - c[i]).norm() - r[i] - z[D];
      J(i, 0) = u.dot(e1);
      J(i, 1) = u.dot(e2);
      if constexpr (D == 3) J(i, 2) = u.dot(e3);
      J(i, D) = -1.0;
    }
    if (F.norm() < 1e-15) break;
    z -= J.partialPivLu().solve(F);
  }
  return z[D];
}
}  // namespace

TEST(EntryPressure, ThreeTouchingEqualSpheresMatchesMSP) {
  // Princen / YADE reference: r_e = 0.08834 R, pc_e = 11.32 γ / R; inscribed 2/√3 − 1
  for (const double R : {1.0, 2.5e-5}) {
    const std::array<Vec3, 3> c = {Vec3(0, 0, 0), Vec3(2 * R, 0, 0), Vec3(R, std::sqrt(3.0) * R, 0)};
    const std::array<double, 3> r = {R, R, R};
    const double re = pg::msp_entry_radius(c, r);
    EXPECT_NEAR(R / re, 11.32, 0.005 * 11.32);
    EXPECT_NEAR(pg::inscribed_circle_radius(c, r) / R, 2.0 / std::sqrt(3.0) - 1.0, 1e-9);
    EXPECT_NEAR(pg::inscribed_circle_radius(c, r) / R, 0.1547, 1e-4);
  }
}

TEST(EntryPressure, DoesNotDependOnFacetOrientationOrVertexOrder) {
  const double R = 1e-4;
  const std::array<Vec3, 3> c = {Vec3(0, 0, 0), Vec3(2.1 * R, 0, 0), Vec3(0.9 * R, 1.8 * R, 0)};
  const std::array<double, 3> r = {R, 0.8 * R, 1.2 * R};
  const double ref = pg::msp_entry_radius(c, r);
  // Rotate about an oblique axis and permute
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const std::array<Vec3, 3> c2 = {Q * c[2] + Vec3(1, 2, 3), Q * c[0] + Vec3(1, 2, 3), Q * c[1] + Vec3(1, 2, 3)};
  const std::array<double, 3> r2 = {r[2], r[0], r[1]};
  EXPECT_NEAR(pg::msp_entry_radius(c2, r2), ref, 1e-8 * ref);
}

TEST(EntryPressure, WidelySeparatedSpheresGiveHalfTheLargestGap) {
  const std::array<double, 3> r = {1.0, 1.0, 1.0};
  // Three spheres far apart in an equilateral triangle: the meniscus spans the largest gap
  const std::array<Vec3, 3> e = {Vec3(0, 0, 0), Vec3(20, 0, 0), Vec3(10, 20 * std::sqrt(0.75), 0)};
  EXPECT_NEAR(pg::msp_entry_radius(e, r), 0.5 * 18.0, 1e-9);
}

TEST(EntryPressure, EntryRadiusLiesBetweenHalfGapAndInscribedRadius) {
  drilos::Rng rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    std::array<Vec3, 3> c;
    std::array<double, 3> r;
    for (int k = 0; k < 3; ++k) {
      c[k] = Vec3(rng.uniform(0, 3), rng.uniform(0, 3), rng.uniform(0, 3));
      r[k] = rng.uniform(0.2, 1.2);
    }
    const double re = pg::msp_entry_radius(c, r);
    const double ri = pg::inscribed_circle_radius(c, r);
    ASSERT_TRUE(std::isfinite(re) && std::isfinite(ri));
    double gmax = -1e300;
    for (int k = 0; k < 3; ++k) gmax = std::max(gmax, (c[(k + 1) % 3] - c[k]).norm() - r[k] - r[(k + 1) % 3]);
    if (ri == 0.0) { EXPECT_EQ(re, 0.0); continue; }
    EXPECT_GE(re, std::min(0.5 * gmax, ri) - 1e-12);
    EXPECT_LE(re, ri * (1 + 1e-12));
  }
}

// The default tolerance (1e-10 of the inscribed radius) holds: the MS-P root agrees with
// a solve to 1e-15 on random facets of gapped, touching and overlapping spheres.
TEST(EntryPressure, DefaultToleranceRootAgreesWithATightSolveWithinOneInTenBillion) {
  drilos::Rng rng(12);
  int interior = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::array<double, 3> r;
    for (int k = 0; k < 3; ++k) r[k] = rng.uniform(0.3, 1.0);
    // Sides from overlapping (−5 %) to gaps of 20 % of the radius sum
    auto side = [&](int i, int j) { return (r[i] + r[j]) * rng.uniform(0.95, 1.2); };
    const double d01 = side(0, 1), d02 = side(0, 2), d12 = side(1, 2);
    if (d12 >= d01 + d02 || d01 >= d02 + d12 || d02 >= d01 + d12) continue;
    const double x2 = (d01 * d01 + d02 * d02 - d12 * d12) / (2.0 * d01);
    const std::array<Vec3, 3> c = {Vec3(0, 0, 0), Vec3(d01, 0, 0), Vec3(x2, std::sqrt(d02 * d02 - x2 * x2), 0)};
    const double ri = pg::inscribed_circle_radius(c, r);
    if (!(ri > 0.0)) continue;
    const double re = pg::msp_entry_radius(c, r);
    const double tight = pg::msp_entry_radius(c, r, 1e-15, 1000);
    EXPECT_NEAR(re, tight, 1e-10 * ri) << "trial " << trial;
    double gmax = -1e300;
    for (int k = 0; k < 3; ++k) gmax = std::max(gmax, (c[(k + 1) % 3] - c[k]).norm() - r[k] - r[(k + 1) % 3]);
    interior += tight > 0.5 * gmax * (1 + 1e-9) && tight < ri * (1 - 1e-9);
  }
  EXPECT_GT(interior, 1000);  // most cases have the root inside the bracket (a real search)
}

TEST(EntryPressure, OverlappingSpheresCloseTheThroatWithoutNaN) {
  const std::array<double, 3> r = {1.0, 1.0, 1.0};
  // Three spheres overlapping so much the triangle is covered
  const std::array<Vec3, 3> c = {Vec3(0, 0, 0), Vec3(1.5, 0, 0), Vec3(0.75, 1.3, 0)};
  EXPECT_EQ(pg::inscribed_circle_radius(c, r), 0.0);
  EXPECT_EQ(pg::msp_entry_radius(c, r), 0.0);
  // Slight overlaps leave a small hole: open, finite, smaller than for touching spheres
  const std::array<Vec3, 3> s = {Vec3(0, 0, 0), Vec3(1.98, 0, 0), Vec3(0.99, 1.98 * std::sqrt(0.75), 0)};
  const double re = pg::msp_entry_radius(s, r);
  EXPECT_TRUE(std::isfinite(re));
  EXPECT_GT(re, 0.0);
  EXPECT_LT(re, 0.08834);
  // Identical centres (fully overlapping): still finite
  const std::array<Vec3, 3> z = {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)};
  EXPECT_EQ(pg::msp_entry_radius(z, r), 0.0);
}

TEST(EntryPressure, CollinearFacetsAreFiniteAndTriviallyOpen) {
  const std::array<double, 3> r = {1.0, 1.0, 1.0};
  // Exactly collinear: a facet of zero area is closed (YADE gives NaN)
  const std::array<Vec3, 3> t = {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(6, 0, 0)};
  EXPECT_EQ(pg::msp_entry_radius(t, r), 0.0);
  EXPECT_EQ(pg::inscribed_circle_radius(t, r), 0.0);
  // Nearly collinear slivers with wide gaps: finite, open, bounded by the triangle's incircle
  // (YADE: huge radii)
  for (const double h : {1e-14, 1e-9, 1e-3, 1.0}) {
    const std::array<Vec3, 3> c = {Vec3(0, 0, 0), Vec3(10, 0, 0), Vec3(5, h, 0)};
    const double re = pg::msp_entry_radius(c, r);
    const double area = 0.5 * 10 * h, perimeter = 10 + 2 * std::hypot(5.0, h);
    EXPECT_TRUE(std::isfinite(re));
    EXPECT_GT(re, 0.0);
    EXPECT_LE(re, 2 * area / perimeter * (1 + 1e-12));
  }
}

TEST(InscribedCircle, MatchesLargestEmptyCircleSearch) {
  drilos::Rng rng(5);
  int checked = 0;
  for (int trial = 0; trial < 200 && checked < 40; ++trial) {
    std::array<Vec3, 3> c = {Vec3(0, 0, 0), Vec3(rng.uniform(2, 3), 0, 0), Vec3(rng.uniform(0.8, 1.6), rng.uniform(1.8, 2.6), 0)};
    std::array<double, 3> r = {rng.uniform(0.5, 1.0), rng.uniform(0.5, 1.0), rng.uniform(0.5, 1.0)};
    const double ri = pg::inscribed_circle_radius(c, r);
    if (!(ri > 0.0)) continue;
    const double ref = newton_tangent<3>(c, r);
    EXPECT_NEAR(ri, ref, 1e-8);
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(InscribedSphere, RegularTetrahedronOfEqualSpheres) {
  // Edge a, spheres R: ρ = a √6 / 4 − R (circumradius minus R)
  const double a = 2.0, R = 0.9;
  const std::array<Vec3, 4> c = {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)};
  const double edge = (c[0] - c[1]).norm();
  std::array<double, 4> r = {R, R, R, R};
  Vec3 centre;
  const double rho = pg::inscribed_sphere_radius(c, r, &centre);
  EXPECT_NEAR(rho, edge * std::sqrt(6.0) / 4.0 - R, 1e-12);
  EXPECT_NEAR(centre.norm(), 0.0, 1e-12);
  (void)a;
}

TEST(InscribedSphere, MatchesLargestEmptySphereSearch) {
  drilos::Rng rng(9);
  int checked = 0;
  for (int trial = 0; trial < 400 && checked < 30; ++trial) {
    std::array<Vec3, 4> c = {Vec3(0, 0, 0), Vec3(2.4, 0, 0), Vec3(1.2, 2.1, 0), Vec3(1.2, 0.7, 2.0)};
    std::array<double, 4> r;
    for (int k = 0; k < 4; ++k) {
      c[k] += Vec3(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3));
      r[k] = rng.uniform(0.6, 1.1);
    }
    Vec3 centre;
    const double rho = pg::inscribed_sphere_radius(c, r, &centre);
    if (!(rho > 0.0)) continue;
    {
      Eigen::Matrix3d T;
      for (int i = 1; i < 4; ++i) T.col(i - 1) = c[i] - c[0];
      const Vec3 l = T.inverse() * (centre - c[0]);
      if (l.minCoeff() < 0 || l.sum() > 1) continue;  // tangent sphere centred outside the cell
    }
    const double ref = newton_tangent<4>(c, r);
    EXPECT_NEAR(rho, ref, 1e-7);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR((centre - c[k]).norm(), r[k] + rho, 1e-10);
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(SolidAngle, OctantAndRegularTetrahedronVertex) {
  EXPECT_NEAR(pg::solid_angle(Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()), std::numbers::pi / 2, 1e-14);
  // Vertex of a regular tetrahedron: acos(23/27)
  const Vec3 o(1, 1, 1);
  EXPECT_NEAR(pg::solid_angle(Vec3(1, -1, -1) - o, Vec3(-1, 1, -1) - o, Vec3(-1, -1, 1) - o), std::acos(23.0 / 27.0), 1e-14);
}

TEST(EntryPressure, WallAsALargeCircleMatchesTheLineLimit) {
  // Two touching spheres of radius R resting on a wall: the circle in the cusp between them
  // and the line has radius R / 4 (Descartes, 1/√ρ = 1/√R + 1/√R). The network represents
  // the wall in a facet by a circle of radius 1e4 × the facet size, as here.
  const double R = 5e-5;
  const double Rw = 1e4 * 4.0 * R;
  const std::array<Vec3, 3> c = {Vec3(-R, 0, 0), Vec3(R, 0, 0), Vec3(0, -R - Rw, 0)};
  const std::array<double, 3> r = {R, R, Rw};
  EXPECT_NEAR(pg::inscribed_circle_radius(c, r) / R, 0.25, 1e-4);
  // The entry radius lies in (0, R / 4) and is finite
  const double re = pg::msp_entry_radius(c, r);
  EXPECT_GT(re, 0.0);
  EXPECT_LT(re, 0.25 * R);
}

// Two spheres above a wall, the wall drawn as a circle 1e2, 1e3 and 1e4 × the facet size:
// the entry radius converges to the line limit at first order in the circle's curvature
// (sagitta), smoothly, and the 1e4 circle of the network is within 1e-5 of it. (The law of
// cosines at the huge circle's centre once lost every digit of that angle: ±2 % noise.)
TEST(EntryPressure, WallCircleEntryRadiusConvergesSmoothlyToTheLineLimit) {
  const double R = 5e-5, size = 4.0 * R;
  for (const double gap : {0.0, 0.1, 0.2}) {
    for (const double height : {1.0, 1.05, 1.15}) {
      std::array<double, 3> re{};
      int q = 0;
      for (const double factor : {1e2, 1e3, 1e4}) {
        const double rw = factor * size;
        const std::array<Vec3, 3> c = {Vec3(-R * (1 + 0.5 * gap), height * R, 0), Vec3(R * (1 + 0.5 * gap), height * R, 0),
                                       Vec3(0, -rw, 0)};
        re[q++] = pg::msp_entry_radius(c, {R, R, rw});
      }
      ASSERT_GT(re[2], 0.0);
      const double d_coarse = std::abs(re[1] - re[0]), d_fine = std::abs(re[2] - re[1]);
      EXPECT_LT(d_fine, 1e-5 * re[2]) << "gap " << gap << " height " << height;
      EXPECT_NEAR(d_fine / d_coarse, 0.1, 0.03) << "gap " << gap << " height " << height;  // first order
    }
  }
}
