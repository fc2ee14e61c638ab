// The coupling's laser adapter: grains outside the surface mask (in free flight) are not
// seen by the laser line; with no mask every grain is.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "coupling/observe.hpp"

using drilos::core::observe::Observer;
using drilos::core::observe::Particles;
using Vec3 = Eigen::Vector3d;

namespace {
// Independent reference: mean over the points of a 640-point line along x (10 mm box) that hit
// a row of touching spheres of radius r lying on the floor, the line passing dy off the row's
// axis: r + √(r² − dy² − dx²) for the sphere under each point (each sphere covers 2r in x).
double row_profile_mean(double r, double dy) {
  const int n = 640;
  double sum = 0;
  int hit = 0;
  for (int k = 0; k < n; ++k) {
    const double x = (k + 0.5) * 10e-3 / n;
    const double dx = x - (2 * std::floor(x / (2 * r)) + 1) * r;
    const double q = r * r - dy * dy - dx * dx;
    if (q < 0) continue;
    sum += r + std::sqrt(q);
    ++hit;
  }
  return sum / hit;
}
}  // namespace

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
  // The row's mean height computed independently (the line runs along the row's crest)
  EXPECT_NEAR(h_masked, row_profile_mean(r, 0.0), 1e-9);
  EXPECT_GT(h_all, h_masked + 1e-3);  // the flier lifts the unmasked mean by ≥ 1 mm
}

TEST(LaserAdapter, ParallelLinesAverageTheirPointsAcrossTheSurface) {
  // Two rows of touching spheres (r = 1 mm) along x, one at y = 2.5 mm resting on the floor,
  // one at y = 7.5 mm raised by h = 1 mm, in a 10 × 10 mm box. The centre line (y = 5 mm)
  // misses both rows; 2 lines (y = 2.5, 7.5 mm) each run along one row's crest; 4 lines
  // (y = 1.25, 3.75, 6.25, 8.75 mm) pass 1.25 mm off the rows' axes, beyond r: all miss
  const double r = 1e-3, h = 1e-3;
  std::vector<Vec3> pos;
  std::vector<double> rad;
  for (int k = 0; k < 5; ++k) {
    pos.emplace_back((2 * k + 1) * r, 2.5e-3, r);
    pos.emplace_back((2 * k + 1) * r, 7.5e-3, r + h);
    rad.push_back(r);
    rad.push_back(r);
  }
  const std::vector<std::int32_t> agg(pos.size(), -1), mat(pos.size(), 0);
  const Vec3 lo(0, 0, 0), hi(10e-3, 10e-3, 4e-3);
  Observer obs;
  const Particles p{pos, rad, agg, mat, {}};
  const int n = 640;
  const double crest = row_profile_mean(r, 0.0);  // one row, the line on its axis
  // Both lines hit every point: the mean of the two rows' profiles
  EXPECT_NEAR(obs.height(p, lo, hi, n, 2), crest + 0.5 * h, 1e-9);
  // 3 lines (y = 1.67, 5, 8.33 mm): the outer two cut each row 0.83 mm off its axis, the
  // centre one hits nothing and adds nothing; the mean over the hit points of the two chords
  EXPECT_NEAR(obs.height(p, lo, hi, n, 3), row_profile_mean(r, 2.5e-3 - 10e-3 / 6.0) + 0.5 * h, 1e-9);
  // The single centre line, or 4 lines, see nothing: an error, not a made-up height
  EXPECT_THROW(obs.height(p, lo, hi, n, 1), std::exception);
  EXPECT_THROW(obs.height(p, lo, hi, n, 4), std::exception);
}
