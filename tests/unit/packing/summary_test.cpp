// Clipped sphere volumes (analytic cases) and the packing summary of a hand-built packing.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "drilos/core/packing.hpp"

namespace drilos::core {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(SphereBoxVolume, MatchesSphereHalfQuarterOctantAndCapFormulas) {
  const Vec3 lo(0, 0, 0), hi(10, 10, 10);
  const double v = 4.0 / 3.0 * kPi;  // unit sphere
  EXPECT_DOUBLE_EQ(sphere_box_volume(Vec3(5, 5, 5), 1.0, lo, hi), v);
  EXPECT_EQ(sphere_box_volume(Vec3(-2, 5, 5), 1.0, lo, hi), 0.0);
  EXPECT_NEAR(sphere_box_volume(Vec3(0, 5, 5), 1.0, lo, hi), v / 2, 1e-9 * v);   // one face through the centre
  EXPECT_NEAR(sphere_box_volume(Vec3(0, 0, 5), 1.0, lo, hi), v / 4, 1e-9 * v);   // an edge
  EXPECT_NEAR(sphere_box_volume(Vec3(10, 0, 10), 1.0, lo, hi), v / 8, 1e-9 * v); // a corner
  // Cap of height h = 0.6 outside: V = v - π h² (3R - h) / 3
  const double h = 0.6;
  EXPECT_NEAR(sphere_box_volume(Vec3(5, 9.6, 5), 1.0, lo, hi), v - kPi * h * h * (3 - h) / 3, 1e-7 * v);
}

TEST(Summary, CountsAndPorositiesOfAHandBuiltCoatedPacking) {
  // Box 1 x 1 x 1.5: coating region z < 0.5 (two spheres r 0.25 touching its top), matrix
  // above (one aggregate of two spheres r 0.2, bonded; one lone sphere of a second aggregate)
  Packing p;
  p.box_hi = Vec3(1, 1, 1.5);
  p.position = {Vec3(0.25, 0.5, 0.25), Vec3(0.75, 0.5, 0.25), Vec3(0.3, 0.5, 1.0), Vec3(0.7, 0.5, 1.0), Vec3(0.5, 0.5, 0.8)};
  p.radius = {0.25, 0.25, 0.2, 0.2, 0.1};
  p.material = {kCoating, kCoating, kMatrix, kMatrix, kMatrix};
  p.aggregate = {-1, -1, 0, 0, 1};
  p.aggregate_class = {0, 1};
  p.bonds = {PackingBond{0, 1, 1.0}, PackingBond{2, 3, 1.0}};
  const PackingSummary s = summarize(p);
  EXPECT_EQ(s.n_particles_matrix, 3u);
  EXPECT_EQ(s.n_particles_coating, 2u);
  EXPECT_EQ(s.n_bonds_matrix, 1u);
  EXPECT_EQ(s.n_bonds_coating, 1u);
  EXPECT_EQ(s.n_bonds_across, 0u);
  EXPECT_EQ(s.n_unbonded_matrix, 1u);
  EXPECT_EQ(s.n_aggregates_coarse, 1u);
  EXPECT_EQ(s.n_aggregates_fine, 1u);
  EXPECT_DOUBLE_EQ(s.coating_top, 0.5);
  const double vc = 2 * 4.0 / 3.0 * kPi * 0.25 * 0.25 * 0.25;
  const double vm = 4.0 / 3.0 * kPi * (2 * 0.008 + 0.001);
  EXPECT_NEAR(s.porosity_coating, 1 - vc / 0.5, 1e-12);
  EXPECT_NEAR(s.porosity_matrix, 1 - vm / 1.0, 1e-12);
}

}  // namespace
}  // namespace drilos::core
