// Two-segment least-squares fit with an exhaustive breakpoint search.
//
// After sorting by x, every partition "first k points left, the rest right" is a
// candidate. With prefix sums of x², x f, f² (left, through the origin) and suffix sums of
// 1, x, f, x², x f, f² (right, with intercept), the residual sum of squares of each
// candidate is O(1), so the whole search is O(n log n) for the sort plus O(n). The winner
// is refitted with two-pass (centred) formulas for accuracy.
#include "drilos/calib/two_segment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <vector>

#include "drilos/base/error.hpp"

namespace drilos::calib {
namespace {

using ld = long double;

std::string num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Closed-form OLS of the two parts of a fixed partition (two-pass, centred).
struct SegmentFits {
  double a, sxx_left;                 // left: a = Σxf / Σx², Σx²
  double b, c, mean_x_right, sxx_right;  // right: centred OLS
  double rss_left, rss_right;
};

SegmentFits fit_partition(const std::vector<double>& xs, const std::vector<double>& fs,
                          std::size_t k) {
  SegmentFits r{};
  const std::size_t n = xs.size();
  // Left segment through the origin: a = Σ x f / Σ x²
  ld sxx = 0, sxf = 0;
  for (std::size_t i = 0; i < k; ++i) {
    sxx += ld(xs[i]) * xs[i];
    sxf += ld(xs[i]) * fs[i];
  }
  r.a = static_cast<double>(sxf / sxx);
  r.sxx_left = static_cast<double>(sxx);
  ld rl = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const ld e = ld(fs[i]) - ld(r.a) * xs[i];
    rl += e * e;
  }
  r.rss_left = static_cast<double>(rl);
  // Right segment with intercept: centred sums
  const ld m = ld(n - k);
  ld mx = 0, mf = 0;
  for (std::size_t i = k; i < n; ++i) {
    mx += xs[i];
    mf += fs[i];
  }
  mx /= m;
  mf /= m;
  ld cxx = 0, cxf = 0;
  for (std::size_t i = k; i < n; ++i) {
    cxx += (xs[i] - mx) * (xs[i] - mx);
    cxf += (xs[i] - mx) * (fs[i] - mf);
  }
  r.b = static_cast<double>(cxf / cxx);
  r.c = static_cast<double>(mf - ld(r.b) * mx);
  r.mean_x_right = static_cast<double>(mx);
  r.sxx_right = static_cast<double>(cxx);
  ld rr = 0;
  for (std::size_t i = k; i < n; ++i) {
    const ld e = ld(fs[i]) - ld(r.b) * xs[i] - ld(r.c);
    rr += e * e;
  }
  r.rss_right = static_cast<double>(rr);
  return r;
}

}  // namespace

TwoSegmentFit fit_two_segment(std::span<const double> x, std::span<const double> f,
                              const TwoSegmentSettings& settings) {
  const std::string& src = settings.source;
  // Validate the input
  if (x.size() != f.size())
    fail(src, "two-segment fit", std::to_string(x.size()) + " pressure values and " +
                                     std::to_string(f.size()) + " strain values",
         "equal numbers");
  if (settings.min_points_per_segment < 2)
    fail(src, "two-segment fit: min_points_per_segment",
         std::to_string(settings.min_points_per_segment), ">= 2");
  if (!(settings.x_star_min < settings.x_star_max))
    fail(src, "two-segment fit: x* search interval",
         "[" + num(settings.x_star_min) + ", " + num(settings.x_star_max) + "]",
         "x_star_min < x_star_max");
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(f[i]))
      fail(src, "two-segment fit: point " + std::to_string(i),
           num(x[i]) + " Pa, strain " + num(f[i]), "finite pressure and strain");
  const std::size_t n = x.size();
  const std::size_t m = static_cast<std::size_t>(settings.min_points_per_segment);

  // Sort the points by x (skipped when they already are)
  std::vector<double> xs(x.begin(), x.end()), fs(f.begin(), f.end());
  if (!std::is_sorted(xs.begin(), xs.end())) {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return x[i] < x[j]; });
    for (std::size_t i = 0; i < n; ++i) {
      xs[i] = x[order[i]];
      fs[i] = f[order[i]];
    }
  }
  // Distinct x values among the first k points (distinct_prefix[k])
  std::vector<std::size_t> distinct_prefix(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    distinct_prefix[i + 1] = distinct_prefix[i] + ((i == 0 || xs[i] > xs[i - 1]) ? 1 : 0);
  const std::size_t n_distinct = distinct_prefix[n];
  if (n_distinct < 2 * m)
    fail(src, "two-segment fit",
         std::to_string(n) + " points with " + std::to_string(n_distinct) + " distinct pressures",
         "at least " + std::to_string(2 * m) + " distinct pressures (" + std::to_string(m) +
             " on each side of the breakpoint)");

  // Prefix sums of 1, x, f, x², x f, f² over the first k sorted points (double: only the
  // winner's residual matters, and it is refitted in long double below); the right part's
  // sums are the totals minus the prefix
  struct Sums { double x, f, xx, xf, ff; };
  std::vector<Sums> pre(n + 1);
  pre[0] = {0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < n; ++i)
    pre[i + 1] = {pre[i].x + xs[i], pre[i].f + fs[i], pre[i].xx + xs[i] * xs[i], pre[i].xf + xs[i] * fs[i],
                  pre[i].ff + fs[i] * fs[i]};
  const Sums tot = pre[n];

  // Exhaustive search over the admissible partitions k (left = first k sorted points)
  std::size_t best_k = 0;
  double best_rss = 0;
  bool found = false;
  for (std::size_t k = 1; k < n; ++k) {
    if (!(xs[k - 1] < xs[k])) continue;  // a breakpoint must separate distinct pressures
    if (distinct_prefix[k] < m || n_distinct - distinct_prefix[k] < m) continue;
    // the gap (x[k-1], x[k]] must meet the search interval
    if (xs[k] < settings.x_star_min || xs[k - 1] >= settings.x_star_max) continue;
    const Sums& l = pre[k];
    if (l.xx <= 0) continue;  // left part all at x = 0: slope a undefined
    const double nr = static_cast<double>(n - k);
    const double rx = tot.x - l.x, rf = tot.f - l.f;
    const double sxx = (tot.xx - l.xx) - rx * rx / nr;
    if (sxx <= 0) continue;
    const double sxf = (tot.xf - l.xf) - rx * rf / nr;
    const double sff = (tot.ff - l.ff) - rf * rf / nr;
    const double rss = (l.ff - l.xf * l.xf / l.xx) + (sff - sxf * sxf / sxx);
    if (!found || rss < best_rss) {
      best_rss = rss;
      best_k = k;
      found = true;
    }
  }
  if (!found)
    fail(src, "two-segment fit",
         "no breakpoint in [" + num(settings.x_star_min) + ", " + num(settings.x_star_max) +
             "] Pa with " + std::to_string(m) + " distinct pressures on each side (pressures " +
             num(xs.front()) + " to " + num(xs.back()) + " Pa)",
         "a search interval that leaves enough points on both sides");

  // Refit the winning partition accurately
  const std::size_t k = best_k;
  const SegmentFits s = fit_partition(xs, fs, k);
  TwoSegmentFit r;
  r.n = static_cast<int>(n);
  r.n_left = static_cast<int>(k);
  r.n_right = static_cast<int>(n - k);
  r.a = s.a;
  r.b = s.b;
  r.c = s.c;
  r.x_left = xs[k - 1];
  r.x_right = xs[k];
  r.rss = s.rss_left + s.rss_right;
  const double dof = static_cast<double>(n) - 4.0;  // a, b, c, x*
  const double sigma2 = dof > 0 ? r.rss / dof : 0.0;
  r.sigma = std::sqrt(sigma2);
  // Goodness of fit against the mean strain
  ld mean_f = 0;
  for (double v : fs) mean_f += v;
  mean_f /= ld(n);
  ld tss = 0;
  for (double v : fs) tss += (v - mean_f) * (v - mean_f);
  r.r2 = tss > 0 ? 1.0 - r.rss / static_cast<double>(tss) : 1.0;
  // OLS standard errors, conditional on the partition
  r.se_a = std::sqrt(sigma2 / s.sxx_left);
  r.se_b = std::sqrt(sigma2 / s.sxx_right);
  r.se_c = std::sqrt(sigma2 * (1.0 / static_cast<double>(n - k) +
                               s.mean_x_right * s.mean_x_right / s.sxx_right));
  r.cov_bc = -sigma2 * s.mean_x_right / s.sxx_right;
  // Breakpoint: the intersection a x = b x + c; evaluate() switches inside the gap
  const double slope_gap = r.a - r.b;
  r.x_star = slope_gap != 0.0 ? r.c / slope_gap : std::numeric_limits<double>::quiet_NaN();
  double xi = std::isfinite(r.x_star) ? r.x_star : 0.5 * (r.x_left + r.x_right);
  if (xi <= r.x_left) xi = std::nextafter(r.x_left, r.x_right);
  if (xi > r.x_right) xi = r.x_right;
  r.x_switch = xi;
  r.jump = (r.b * xi + r.c) - r.a * xi;
  // se of x* by the delta method on c / (a - b)
  if (slope_gap != 0.0) {
    const double g2 = slope_gap * slope_gap;
    const double ga = -r.c / g2, gb = r.c / g2, gc = 1.0 / slope_gap;
    const double var = ga * ga * r.se_a * r.se_a + gb * gb * r.se_b * r.se_b +
                       gc * gc * r.se_c * r.se_c + 2.0 * gb * gc * r.cov_bc;
    r.se_x_star = std::sqrt(std::max(var, 0.0));
  } else {
    r.se_x_star = std::numeric_limits<double>::infinity();
  }
  return r;
}

double evaluate(const TwoSegmentFit& fit, double x) {
  return x < fit.x_switch ? fit.a * x : fit.b * x + fit.c;
}

}  // namespace drilos::calib
