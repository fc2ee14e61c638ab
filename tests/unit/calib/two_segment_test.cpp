// Two-segment fit: exact recovery, noise within standard errors, standard errors against
// Monte Carlo, and clear errors on curves that cannot be fitted.
#include "drilos/calib/two_segment.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"

using drilos::calib::fit_two_segment;
using drilos::calib::TwoSegmentFit;

namespace {

// Paper Table 2 (matrix) slopes and a continuous curve with its kink at x* = 1700 Pa.
constexpr double kA = 2.36e-5, kB = 1.38e-6, kXs = 1700.0;
constexpr double kC = (kA - kB) * kXs;

double truth(double x, double a = kA, double b = kB, double c = kC, double xs = kXs) {
  return x < xs ? a * x : b * x + c;
}

// Unevenly spaced pressures in [0, 9500] Pa, in shuffled order.
std::vector<double> uneven_pressures(int n, drilos::Rng& rng) {
  std::vector<double> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = 9500.0 * std::pow(rng.uniform(), 0.8);
  return x;
}

}  // namespace

TEST(TwoSegmentFit, RecoversContinuousPiecewiseLinearCurveExactlyWithoutNoise) {
  drilos::Rng rng(11);
  const auto x = uneven_pressures(300, rng);
  std::vector<double> f;
  for (double xi : x) f.push_back(truth(xi));
  const TwoSegmentFit fit = fit_two_segment(x, f);
  EXPECT_NEAR(fit.a, kA, 1e-12 * kA);
  EXPECT_NEAR(fit.b, kB, 1e-10 * kB);
  EXPECT_NEAR(fit.c, kC, 1e-10 * kC);
  EXPECT_NEAR(fit.x_star, kXs, 1e-7 * kXs);
  EXPECT_LT(fit.x_left, kXs);
  EXPECT_GE(fit.x_right, kXs);
  EXPECT_LT(fit.rss, 1e-20);
  EXPECT_NEAR(fit.r2, 1.0, 1e-12);
  EXPECT_NEAR(fit.jump, 0.0, 1e-12);
}

TEST(TwoSegmentFit, RecoversDiscontinuousCurvePartitionAndCoefficientsExactly) {
  // Paper Table 2 (coated) with the break at 3000 Pa: the lines do not meet there
  const double a = 4.46e-6, b = 3.57e-7, c = 1.86e-2, xs = 3000.0;
  drilos::Rng rng(12);
  const auto x = uneven_pressures(400, rng);
  std::vector<double> f;
  for (double xi : x) f.push_back(truth(xi, a, b, c, xs));
  const TwoSegmentFit fit = fit_two_segment(x, f);
  EXPECT_NEAR(fit.a, a, 1e-11 * a);
  EXPECT_NEAR(fit.b, b, 1e-9 * b);
  EXPECT_NEAR(fit.c, c, 1e-10 * c);
  EXPECT_LT(fit.x_left, xs);  // the partition brackets the true break
  EXPECT_GE(fit.x_right, xs);
  EXPECT_NEAR(fit.jump, (b * fit.x_switch + c) - a * fit.x_switch, 1e-15);
  EXPECT_GT(fit.jump, 0.005);  // 0.0197 - 0.0134 at 3000 Pa
  // The fitted curve reproduces every point
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(drilos::calib::evaluate(fit, x[i]), f[i], 1e-12);
}

TEST(TwoSegmentFit, NoisyCurveEstimatesLieWithinThreeStandardErrors) {
  drilos::Rng rng(13);
  const auto x = uneven_pressures(500, rng);
  std::vector<double> f;
  for (double xi : x) f.push_back(truth(xi) + 1e-3 * rng.normal());
  const TwoSegmentFit fit = fit_two_segment(x, f);
  EXPECT_LT(std::abs(fit.a - kA), 3 * fit.se_a);
  EXPECT_LT(std::abs(fit.b - kB), 3 * fit.se_b);
  EXPECT_LT(std::abs(fit.c - kC), 3 * fit.se_c);
  EXPECT_LT(std::abs(fit.x_star - kXs), 3 * fit.se_x_star);
  EXPECT_NEAR(fit.sigma, 1e-3, 1e-4);  // residual sd estimates the noise
  EXPECT_GT(fit.se_a, 0);
}

TEST(TwoSegmentFit, StandardErrorsMatchMonteCarloSpreadWithin20Percent) {
  // 1000 noisy replicates of one design: the sd of the estimates over the replicates is
  // compared with the mean of the standard errors the fit reports.
  drilos::Rng rng(14);
  const int n = 250, reps = 1000;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = 9500.0 * (i + 0.5) / n;
  double est[4][2] = {}, se[4] = {};
  std::vector<double> f(n);
  for (int r = 0; r < reps; ++r) {
    for (int i = 0; i < n; ++i) f[static_cast<std::size_t>(i)] = truth(x[static_cast<std::size_t>(i)]) + 1.5e-3 * rng.normal();
    const TwoSegmentFit fit = fit_two_segment(x, f);
    const double v[4] = {fit.a, fit.b, fit.c, fit.x_star};
    const double s[4] = {fit.se_a, fit.se_b, fit.se_c, fit.se_x_star};
    for (int k = 0; k < 4; ++k) {
      est[k][0] += v[k];
      est[k][1] += v[k] * v[k];
      se[k] += s[k];
    }
  }
  const char* names[4] = {"a", "b", "c", "x*"};
  for (int k = 0; k < 4; ++k) {
    const double mean = est[k][0] / reps;
    const double mc_sd = std::sqrt(est[k][1] / reps - mean * mean);
    const double mean_se = se[k] / reps;
    std::printf("%s: Monte-Carlo sd %.4g, mean reported se %.4g, ratio %.3f\n", names[k], mc_sd, mean_se,
                mean_se / mc_sd);
    EXPECT_NEAR(mean_se / mc_sd, 1.0, 0.2) << names[k] << ": Monte-Carlo sd " << mc_sd << ", mean se " << mean_se;
  }
}

TEST(TwoSegmentFit, TiedPressuresAreNeverSplitAndInputOrderDoesNotMatter) {
  // A hold at 0 Pa and repeated readings: the partition falls between distinct pressures
  std::vector<double> x, f;
  for (int i = 0; i < 20; ++i) { x.push_back(0.0); f.push_back(0.0); }
  for (int i = 0; i < 200; ++i) {
    const double p = 50.0 * (i / 2);  // every pressure twice
    x.push_back(p);
    f.push_back(truth(p));
  }
  const TwoSegmentFit fit = fit_two_segment(x, f);
  EXPECT_LT(fit.x_left, fit.x_right);
  EXPECT_NEAR(fit.a, kA, 1e-12 * kA);
  std::vector<double> xr(x.rbegin(), x.rend()), fr(f.rbegin(), f.rend());
  const TwoSegmentFit rev = fit_two_segment(xr, fr);
  EXPECT_EQ(rev.n_left, fit.n_left);
  EXPECT_NEAR(rev.b, fit.b, 1e-12 * kB);
}

TEST(TwoSegmentFit, TooFewPointsOnOneSideIsAClearError) {
  std::vector<double> x, f;
  for (int i = 0; i < 8; ++i) { x.push_back(100.0 * i); f.push_back(truth(100.0 * i)); }
  drilos::calib::TwoSegmentSettings s;
  s.min_points_per_segment = 5;
  s.source = "curve.csv";
  try {
    fit_two_segment(x, f, s);
    FAIL() << "expected an error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("curve.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("5 on each side"), std::string::npos) << e.what();
  }
  // Enough points, but a search interval that leaves too few above x*
  std::vector<double> x2, f2;
  for (int i = 0; i < 40; ++i) { x2.push_back(100.0 * i); f2.push_back(truth(100.0 * i)); }
  s.x_star_min = 3700.0;
  EXPECT_THROW(fit_two_segment(x2, f2, s), drilos::Error);
}

TEST(TwoSegmentFit, RejectsNonFiniteValuesAndMismatchedSizes) {
  std::vector<double> x(20), f(20);
  for (int i = 0; i < 20; ++i) { x[static_cast<std::size_t>(i)] = i * 100.0; f[static_cast<std::size_t>(i)] = truth(i * 100.0); }
  f[7] = std::nan("");
  EXPECT_THROW(fit_two_segment(x, f), drilos::Error);
  std::vector<double> short_f(19, 0.0);
  EXPECT_THROW(fit_two_segment(x, short_f), drilos::Error);
}
