// Pendular bridge law against limits and against an independent numerical solution of the
// Laplace–Young equation (RK4 integration of the meniscus profile, shooting on the neck).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <numbers>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "drilos/core/bridge.hpp"
#include "laplace_young.hpp"

namespace {

using drilos::core::BridgeLaw;
using drilos::core::bridge_effective_radius;
using drilos::core::bridge_rupture_distance;
using drilos::core::pendular_bridge;
constexpr double kPi = std::numbers::pi;
constexpr double kGamma = 0.0728;  // [N/m]
constexpr double kR = 26e-6;       // [m] a coarse primary

// The reference itself: with zero suction the profile is a catenoid y = y0 cosh(x / y0).
TEST(LaplaceYoungReference, ZeroSuctionProfileIsCatenoid) {
  const double y0 = 0.3;
  drilos::test::LyState s{0.0, y0, 0.0};
  const double h = 1e-3;
  for (int i = 0; i < 1000; ++i) s = drilos::test::ly_rk4(s, 0.0, h);
  EXPECT_NEAR(s.y, y0 * std::cosh(s.x / y0), 1e-9);
}

// The reference converges with resolution (RK4 steps per radian of tangent turn).
TEST(LaplaceYoungReference, GapConvergesWithStepSize) {
  const auto coarse = drilos::test::ly_from_neck(0.2, 20.0, 1.0, 0.5, 300.0);
  const auto fine = drilos::test::ly_from_neck(0.2, 20.0, 1.0, 0.5, 3000.0);
  ASSERT_TRUE(coarse.ok && fine.ok);
  EXPECT_NEAR(coarse.gap, fine.gap, 1e-8);
}

// Small bridges at contact: F → 2π γ R* (Derjaguin), approached from below as pc grows.
TEST(PendularBridge, ForceTendsToTwoPiGammaRStarAtContact) {
  for (const BridgeLaw law : {BridgeLaw::laplace_young, BridgeLaw::toroidal}) {
    for (const double ratio : {1.0, 0.5, 0.2}) {
      const double r1 = kR, r2 = ratio * kR, rs = bridge_effective_radius(r1, r2);
      double last_error = 1.0;
      for (const double t : {1e2, 1e3, 1e4, 1e5}) {  // pc R*/γ
        const auto b = pendular_bridge(r1, r2, 0.0, t * kGamma / rs, kGamma, law);
        ASSERT_TRUE(b.exists);
        const double error = 1.0 - b.force / (2.0 * kPi * kGamma * rs);
        EXPECT_GT(error, 0.0);
        EXPECT_LT(error, last_error) << "ratio " << ratio << " t " << t;
        last_error = error;
      }
      EXPECT_LT(last_error, 0.005) << "ratio " << ratio;
    }
  }
}

// At imposed suction the force falls with the gap and vanishes past the rupture distance.
TEST(PendularBridge, ForceDecreasesWithSeparationAndVanishesAfterRupture) {
  for (const BridgeLaw law : {BridgeLaw::laplace_young, BridgeLaw::toroidal}) {
    for (const double pc : {500.0, 3000.0, 10000.0}) {
      const double r2 = 0.6 * kR;
      const double rupture = bridge_rupture_distance(kR, r2, pc, kGamma, law);
      ASSERT_GT(rupture, 0.0);
      double last = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= 40; ++i) {
        const double gap = rupture * 0.999 * i / 40.0;
        const auto b = pendular_bridge(kR, r2, gap, pc, kGamma, law);
        ASSERT_TRUE(b.exists) << "gap " << gap;
        EXPECT_LT(b.force, last) << "gap " << gap;
        EXPECT_NEAR(b.rupture_distance, rupture, 1e-9 * rupture);
        last = b.force;
      }
      const auto after = pendular_bridge(kR, r2, 1.001 * rupture, pc, kGamma, law);
      EXPECT_FALSE(after.exists);
      EXPECT_EQ(after.force, 0.0);
    }
  }
}

// Higher suction, smaller bridge: the rupture distance shrinks as pc grows.
TEST(PendularBridge, RuptureDistanceShrinksWithSuction) {
  double last = std::numeric_limits<double>::infinity();
  for (const double pc : {100.0, 1000.0, 10000.0, 100000.0}) {
    const double d = bridge_rupture_distance(kR, kR, pc, kGamma);
    EXPECT_LT(d, last);
    last = d;
  }
}

// The exact law against the RK4 reference: force and rupture distance over the whole
// stable branch, several size ratios and suctions (bridge sizes from 0.1 % to 40 % of R*).
TEST(PendularBridge, LaplaceYoungLawMatchesNumericalProfileWithinHalfPercent) {
  double worst = 0.0;
  for (const double ratio : {1.0, 0.5, 0.25}) {
    const double r1 = kR, r2 = ratio * kR, rs = bridge_effective_radius(r1, r2);
    for (const double t : {1000.0, 50.0, 5.0, 1.0}) {
      const double pc = t * kGamma / rs, tl = pc / kGamma;  // tl: pc/γ [1/m]
      const auto ref0 = drilos::test::ly_solve(r1, r2, 0.0, tl);
      const double rupture = bridge_rupture_distance(r1, r2, pc, kGamma);
      EXPECT_NEAR(rupture, ref0.rupture_gap, 0.005 * ref0.rupture_gap) << ratio << " " << t;
      for (const double f : {0.0, 0.25, 0.5, 0.75, 0.9, 0.98}) {
        const double gap = f * ref0.rupture_gap;
        const auto ref = drilos::test::ly_solve(r1, r2, gap, tl);
        const auto b = pendular_bridge(r1, r2, gap, pc, kGamma);
        ASSERT_TRUE(ref.exists && b.exists) << ratio << " " << t << " " << f;
        const double err = std::abs(b.force - kGamma * ref.force) / (kGamma * ref.force);
        worst = std::max(worst, err);
        EXPECT_LT(err, 0.005) << "ratio " << ratio << " t " << t << " gap/rupture " << f;
        EXPECT_NEAR(b.neck_radius, ref.neck, 0.005 * ref.neck);
      }
    }
  }
  std::printf("worst relative force error vs RK4 Laplace-Young: %.2e\n", worst);
}

// The toroidal law is within 5 % of the Laplace–Young profile in its valid range: gaps up
// to a quarter of the rupture distance, pc R*/γ ≥ 5 (it degrades near rupture).
TEST(PendularBridge, ToroidalLawWithinFivePercentInItsValidRange) {
  for (const double ratio : {1.0, 0.5, 0.25}) {
    const double r1 = kR, r2 = ratio * kR, rs = bridge_effective_radius(r1, r2);
    for (const double t : {1000.0, 50.0, 5.0}) {
      const double pc = t * kGamma / rs, tl = pc / kGamma;
      const auto ref0 = drilos::test::ly_solve(r1, r2, 0.0, tl);
      for (const double f : {0.0, 0.1, 0.25}) {
        const double gap = f * ref0.rupture_gap;
        const auto ref = drilos::test::ly_solve(r1, r2, gap, tl);
        const auto b = pendular_bridge(r1, r2, gap, pc, kGamma, BridgeLaw::toroidal);
        ASSERT_TRUE(ref.exists && b.exists);
        EXPECT_NEAR(b.force, kGamma * ref.force, 0.05 * kGamma * ref.force)
            << "ratio " << ratio << " t " << t << " gap/rupture " << f;
      }
    }
  }
}

// Swapping the spheres swaps the filling angles and leaves the force unchanged.
TEST(PendularBridge, SymmetricInSphereOrder) {
  const auto a = pendular_bridge(kR, 0.4 * kR, 1e-6, 4000.0, kGamma);
  const auto b = pendular_bridge(0.4 * kR, kR, 1e-6, 4000.0, kGamma);
  ASSERT_TRUE(a.exists);
  EXPECT_DOUBLE_EQ(a.force, b.force);
  EXPECT_DOUBLE_EQ(a.filling_angle_1, b.filling_angle_2);
  EXPECT_LT(a.filling_angle_1, a.filling_angle_2);  // the smaller sphere is wetted wider
}

// Overlapping spheres (DEM contacts) count as touching.
TEST(PendularBridge, OverlapCountsAsContact) {
  const auto a = pendular_bridge(kR, kR, -1e-7, 4000.0, kGamma);
  const auto b = pendular_bridge(kR, kR, 0.0, 4000.0, kGamma);
  EXPECT_DOUBLE_EQ(a.force, b.force);
}

// A kept solver solves the touching bridge of a pair once and hands it out again for every
// contact of that pair (any overlap, either sphere order, between bridges at other gaps and of
// other pairs): each result is, field for field and bit for bit, a fresh solve's.
TEST(PendularBridge, KeptSolverGivesTouchingPairsTheFreshSolveBitForBit) {
  for (const BridgeLaw law : {BridgeLaw::laplace_young, BridgeLaw::toroidal}) {
    drilos::core::BridgeSolver kept(4000.0, kGamma, law);
    struct Call { double r1, r2, gap; };
    const Call calls[] = {{kR, 0.4 * kR, 0.0},       {kR, 0.4 * kR, -1e-7},  {0.4 * kR, kR, -3e-6},
                          {kR, 0.4 * kR, 0.2e-6},    {kR, kR, -2e-7},        {0.4 * kR, kR, 0.0},
                          {kR, kR, 0.1e-6},          {kR, 0.4 * kR, -0.5 * kR}, {kR, kR, 0.0}};
    for (int round = 0; round < 2; ++round)
      for (const Call& c : calls) {
        const auto a = kept(c.r1, c.r2, c.gap);
        const auto b = pendular_bridge(c.r1, c.r2, c.gap, 4000.0, kGamma, law);
        ASSERT_TRUE(a.exists);
        EXPECT_EQ(a.force, b.force) << c.r1 << " " << c.r2 << " " << c.gap;
        EXPECT_EQ(a.neck_radius, b.neck_radius);
        EXPECT_EQ(a.filling_angle_1, b.filling_angle_1);
        EXPECT_EQ(a.filling_angle_2, b.filling_angle_2);
        EXPECT_EQ(a.rupture_distance, b.rupture_distance);
      }
  }
}

// The neck solve is converged: the RK4 profile from the returned neck radius spans the
// imposed gap to 1e-8 R* (the reference is good to ~1e-10 R* at this resolution).
TEST(PendularBridge, ReturnedNeckRadiusReproducesTheImposedGap) {
  for (const double ratio : {1.0, 0.45}) {
    const double r1 = kR, r2 = ratio * kR, rs = bridge_effective_radius(r1, r2);
    for (const double t : {500.0, 20.0, 2.0}) {
      const double pc = t * kGamma / rs;
      const double rupture = bridge_rupture_distance(r1, r2, pc, kGamma);
      for (const double f : {0.0, 0.2, 0.5, 0.8, 0.95}) {
        const double gap = f * rupture;
        const auto b = pendular_bridge(r1, r2, gap, pc, kGamma);
        ASSERT_TRUE(b.exists);
        const auto ref = drilos::test::ly_from_neck(b.neck_radius, pc / kGamma, r1, r2, 4000.0);
        ASSERT_TRUE(ref.ok);
        EXPECT_NEAR(ref.gap, gap, 1e-8 * rs) << "ratio " << ratio << " t " << t << " gap/rupture " << f;
      }
    }
  }
}

// One solver reused over more radius pairs than it caches (entries evicted and rebuilt)
// gives exactly the single-bridge results.
TEST(PendularBridge, ReusedSolverMatchesSingleBridgesAcrossCacheEvictions) {
  const double pc = 2500.0;
  drilos::core::BridgeSolver solver(pc, kGamma);
  drilos::Rng rng(9);
  for (int round = 0; round < 2; ++round) {
    for (int pair = 0; pair < 90; ++pair) {
      const double r1 = kR * (0.5 + 0.01 * pair), r2 = kR * (1.4 - 0.007 * pair);
      const double rupture = bridge_rupture_distance(r1, r2, pc, kGamma);
      for (int k = 0; k < 3; ++k) {
        const double gap = rupture * rng.uniform(-0.1, 1.05);
        const auto a = solver(r1, r2, gap);
        const auto b = pendular_bridge(r1, r2, gap, pc, kGamma);
        ASSERT_EQ(a.exists, b.exists);
        EXPECT_EQ(a.force, b.force);
        EXPECT_EQ(a.neck_radius, b.neck_radius);
        EXPECT_EQ(a.filling_angle_1, b.filling_angle_1);
      }
    }
  }
}

TEST(PendularBridge, RejectsNonPositiveInputs) {
  EXPECT_THROW(pendular_bridge(0.0, kR, 0.0, 1000.0, kGamma), drilos::Error);
  EXPECT_THROW(pendular_bridge(kR, kR, 0.0, 0.0, kGamma), drilos::Error);
  EXPECT_THROW(pendular_bridge(kR, kR, 0.0, 1000.0, -1.0), drilos::Error);
}

}  // namespace
