// The geometric compaction engine: hand-worked cases, jamming density, thread independence.
#include <omp.h>

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "drilos/base/hash.hpp"
#include "drilos/base/random.hpp"
#include "packing/relax.hpp"

namespace drilos::core::detail {
namespace {

Container big_box() { return Container{.kind = Container::kBox, .lo = Vec3::Constant(-1.0), .hi = Vec3::Constant(1.0)}; }

TEST(Relaxation, TwoOverlappingSpheresSeparateAlongTheirLineAboutTheirMidpoint) {
  // Radii 0.1 and 0.2, centres 0.2 apart (overlap 0.1): equal and opposite pushes on unit
  // masses separate them along x to at least 0.3, the midpoint fixed (momentum)
  std::vector<Vec3> x{Vec3(0.0, 0.0, 0.0), Vec3(0.2, 0.0, 0.0)};
  const std::vector<double> r{0.1, 0.2};
  Relaxer relaxer(&x, &r);
  const double ovl = relaxer.relax(big_box(), 1000, 1e-9);
  EXPECT_LT(ovl, 1e-9);
  const double d = (x[1] - x[0]).norm();
  EXPECT_GE(d, 0.3 - 1e-10);
  EXPECT_LE(d, 0.4);  // FIRE's inertia may overshoot, by less than the initial overlap
  EXPECT_EQ(x[0].y(), 0.0);
  EXPECT_EQ(x[1].z(), 0.0);
  EXPECT_NEAR((0.5 * (x[0] + x[1]) - Vec3(0.1, 0, 0)).norm(), 0.0, 1e-15);
}

TEST(Relaxation, SpherePokingThroughAWallIsPushedInside) {
  const std::vector<double> r{0.1};
  std::vector<Vec3> x{Vec3(0.95, 0.0, -0.97)};
  Relaxer relaxer(&x, &r);
  EXPECT_LT(relaxer.relax(big_box(), 1000, 1e-9), 1e-9);
  EXPECT_LE(x[0].x(), 0.9 + 1e-10);
  EXPECT_GE(x[0].z(), -0.9 - 1e-10);
  EXPECT_GT(x[0].x(), 0.5);
  std::vector<Vec3> y{Vec3(0.0, 0.5, 0.0)};
  Relaxer in_ball(&y, &r);
  EXPECT_LT(in_ball.relax(Container{.kind = Container::kSphere, .centre = Vec3::Zero(), .radius = 0.4}, 1000, 1e-9), 1e-9);
  EXPECT_LE(y[0].norm(), 0.3 + 1e-10);
  EXPECT_EQ(y[0].x(), 0.0);  // pushed radially
}

TEST(Jamming, MonodisperseSpheresJamBetweenLooseAndCloseRandomPacking) {
  // Frictionless, compressed slowly: the jammed solid fraction of equal spheres lies near
  // random close packing (0.64, Scott & Kilgour 1969); walls lower it slightly.
  Rng rng(7);
  const std::size_t n = 800;
  std::vector<Vec3> x(n);
  const std::vector<double> r(n, 0.05);
  const double edge = std::cbrt(n * 4.0 / 3.0 * std::numbers::pi * 0.05 * 0.05 * 0.05 / 0.2);
  for (auto& p : x) p = Vec3(rng.uniform(0.05, edge - 0.05), rng.uniform(0.05, edge - 0.05), rng.uniform(0.05, edge - 0.05));
  Container box{.kind = Container::kBox, .lo = Vec3::Zero(), .hi = Vec3::Constant(edge)};
  box = compact_to_jamming(x, r, box, 5e-3, 300, 0.02, 1e-3);
  const double phi = n * 4.0 / 3.0 * std::numbers::pi * 0.05 * 0.05 * 0.05 / (box.hi - box.lo).prod();
  EXPECT_GT(phi, 0.55);
  EXPECT_LT(phi, 0.66);
  Relaxer check(&x, &r);
  EXPECT_LT(check.max_overlap(box), 5e-3);
}

TEST(Relaxation, ResultDoesNotDependOnTheThreadCount) {
  // Above the parallel threshold (20 000 spheres): 1 and 2 threads give the same bytes
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    Rng rng(3);
    std::vector<Vec3> x(25000);
    const std::vector<double> r(x.size(), 0.01);
    for (auto& p : x) p = Vec3(rng.uniform(), rng.uniform(), rng.uniform());
    Relaxer relaxer(&x, &r);
    relaxer.relax(Container{.kind = Container::kBox, .lo = Vec3::Zero(), .hi = Vec3::Ones()}, 20, 0.0);
    Hasher h;
    h.bytes(x.data(), x.size() * sizeof(Vec3));
    return h.digest();
  };
  const auto one = run(1);
  EXPECT_EQ(one, run(2));
  omp_set_num_threads(1);
}

}  // namespace
}  // namespace drilos::core::detail
