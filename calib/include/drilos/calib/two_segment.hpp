#pragma once
// Two-segment (bilinear) fit of a strain–pressure curve (seed §2.5–2.6, docs/physics.md §7):
//   f(x) = a x          for x <  x*   (primary compression, through the origin)
//   f(x) = b x + c      for x >= x*   (secondary compression after the crushing stress)
// x is the pressure head [Pa], f the true strain [-]. The two segments are independent
// (no continuity constraint), each fitted in closed form by ordinary least squares; x* is
// found by exhausting every partition of the x-sorted points into a left and a right part.
//
//   drilos::calib::TwoSegmentFit fit = drilos::calib::fit_two_segment(x, f);
//   fit.a, fit.se_a, ..., fit.x_star, fit.se_x_star, fit.r2
#include <limits>
#include <span>
#include <string>

namespace drilos::calib {

struct TwoSegmentSettings {
  int min_points_per_segment = 5;  // points (with distinct x) required on each side of x*
  double x_star_min = -std::numeric_limits<double>::infinity();  // search interval for x* [Pa]
  double x_star_max = std::numeric_limits<double>::infinity();   // [Pa]
  std::string source = "curve";    // name used in error messages (file or sample)
};

struct TwoSegmentFit {
  // Estimates
  double a = 0;       // [1/Pa] slope of the first segment
  double b = 0;       // [1/Pa] slope of the second segment
  double c = 0;       // [-] intercept of the second segment
  // Breakpoint. The least-squares criterion of the unconstrained model is constant for any
  // breakpoint inside the gap (x_left, x_right] between the two parts, and the partition
  // itself is a poor estimator near a kink (its Monte-Carlo spread is ~3x that of the
  // intersection, tests/unit/calib). The continuous breakpoint position is therefore the
  // intersection of the two fitted lines, a x* = b x* + c, which is root-n consistent.
  double x_star = 0;  // [Pa] c / (a - b); NaN if a == b
  double x_switch = 0;  // [Pa] where evaluate() switches lines: x_star clamped into the gap
  double jump = 0;      // [-] (b x_switch + c) - a x_switch: discontinuity of the fit there
  double x_left = 0;   // [Pa] largest x of the first segment
  double x_right = 0;  // [Pa] smallest x of the second segment
  // Standard errors: OLS formulas conditional on the partition, with the pooled residual
  // variance sigma² = RSS / (n - 4); cov(b, c) from the second segment (a is independent).
  double se_a = 0, se_b = 0, se_c = 0;
  double cov_bc = 0;
  // Standard error of x*: delta method on the intersection x* = c / (a - b)
  // (Var = g' Σ g with g = (-c, c, a - b) / (a - b)²); checked against Monte Carlo.
  double se_x_star = 0;
  // Goodness of fit
  double rss = 0;    // residual sum of squares [-²]
  double sigma = 0;  // residual standard deviation sqrt(RSS / (n - 4)) [-]
  double r2 = 0;     // 1 - RSS / TSS
  int n = 0, n_left = 0, n_right = 0;
};

// Fits the two segments to the points (x[i], f[i]); x need not be sorted or evenly spaced.
// Throws drilos::Error (naming settings.source) on non-finite values, size mismatch, or
// fewer than min_points_per_segment points with distinct x on either side of every
// admissible breakpoint.
TwoSegmentFit fit_two_segment(std::span<const double> x, std::span<const double> f,
                              const TwoSegmentSettings& settings = {});

// The fitted curve at x: a x below x_switch, b x + c from x_switch on.
double evaluate(const TwoSegmentFit& fit, double x);

}  // namespace drilos::calib
