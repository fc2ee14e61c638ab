// The coupling's laser adapter: grains outside the surface mask (in free flight) are not
// seen by the laser line; with no mask every grain is.
#include <gtest/gtest.h>

#include <vector>

#include "coupling/observe.hpp"

using drilos::core::observe::Observer;
using drilos::core::observe::Particles;
using Vec3 = Eigen::Vector3d;

TEST(LaserAdapter, GrainInFlightIsNotTheSurface) {
  // A row of touching spheres (r = 1 mm, tops at 2 mm) across the box, and one grain far above
  const double r = 1e-3;
  std::vector<Vec3> pos;
  std::vector<double> rad;
  for (int k = 0; k < 5; ++k) {
    pos.emplace_back((2 * k + 1) * r, 5e-3, r);
    rad.push_back(r);
  }
  pos.emplace_back(5e-3, 5e-3, 20e-3);
  rad.push_back(r);
  const std::vector<std::int32_t> agg(pos.size(), -1), mat(pos.size(), 0);
  const Vec3 lo(0, 0, 0), hi(10e-3, 10e-3, 3e-3);
  Observer obs;
  std::vector<std::uint8_t> surface(pos.size(), 1);
  surface.back() = 0;
  const double h_masked = obs.height(Particles{pos, rad, agg, mat, surface}, lo, hi, 640);
  const double h_all = obs.height(Particles{pos, rad, agg, mat, {}}, lo, hi, 640);
  // The row's mean height computed independently as the mean over the line
  // of r + √(r² − dx²) for the sphere under each point (each sphere covers 2r of the line)
  double sum = 0;
  const int n = 640;
  for (int k = 0; k < n; ++k) {
    const double x = (k + 0.5) * 10e-3 / n;
    const double dx = x - (2 * std::floor(x / (2 * r)) + 1) * r;
    sum += r + std::sqrt(std::max(0.0, r * r - dx * dx));
  }
  EXPECT_NEAR(h_masked, sum / n, 1e-9);
  EXPECT_GT(h_all, h_masked + 1e-3);  // the flier lifts the unmasked mean by ≥ 1 mm
}
