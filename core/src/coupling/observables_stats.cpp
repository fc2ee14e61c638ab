// Statistics observables: particle speeds over a pressure step and the throat radius
// distribution with the paper's classes P1–P4 (paper §3.1, Fig. 6).
#include <algorithm>
#include <cmath>
#include <string>

#include "drilos/base/error.hpp"
#include "drilos/core/observables.hpp"

namespace drilos::core {

// Welford's running mean and variance of |v| over every particle of every sample
void SpeedStats::add(std::span<const Vec3> velocity) {
  for (const Vec3& v : velocity) {
    const double s = v.norm();
    ++n;
    const double delta = s - mean;
    mean += delta / static_cast<double>(n);
    m2 += delta * (s - mean);
    max = std::max(max, s);
  }
}

int throat_class(double r) {
  if (r > kThroatClassBounds[0]) return 0;  // P1 > 1e-4 m: inter-aggregate
  if (r > kThroatClassBounds[1]) return 1;  // P2: within the 1 mm aggregates
  if (r > kThroatClassBounds[2]) return 2;  // P3: within the 0.4 mm aggregates
  return 3;                                 // P4 ≤ 1.3e-6 m: within the coating
}

ThroatDistribution throat_distribution(std::span<const double> throat_radius,
                                       const ThroatHistogramSettings& s) {
  require(s.n_bins >= 1 && s.r_min > 0.0 && s.r_max > s.r_min,
          "throat_distribution: bins (" + std::to_string(s.n_bins) + ", " +
              std::to_string(s.r_min) + " m, " + std::to_string(s.r_max) +
              " m), expected n_bins >= 1 and 0 < r_min < r_max");
  ThroatDistribution d;
  // Log-spaced edges 10^(log r_min + k (log r_max − log r_min) / n): decades land exactly
  const double e_lo = std::log10(s.r_min), e_hi = std::log10(s.r_max);
  const double span = std::log(s.r_max / s.r_min);
  d.bin_edges.resize(static_cast<std::size_t>(s.n_bins) + 1);
  for (int k = 0; k <= s.n_bins; ++k)
    d.bin_edges[static_cast<std::size_t>(k)] = std::pow(10.0, e_lo + (e_hi - e_lo) * k / s.n_bins);
  d.bin_edges.front() = s.r_min;
  d.bin_edges.back() = s.r_max;
  d.bin_count.assign(static_cast<std::size_t>(s.n_bins), 0);
  // Classes and bins
  for (double r : throat_radius) {
    if (!(r > 0.0)) {
      ++d.n_closed;
      continue;
    }
    ++d.n_open;
    ++d.class_count[static_cast<std::size_t>(throat_class(r))];
    if (r < s.r_min) {
      ++d.underflow;
    } else if (r >= s.r_max) {
      ++d.overflow;
    } else {
      int b = static_cast<int>(std::floor(s.n_bins * std::log(r / s.r_min) / span));
      b = std::clamp(b, 0, s.n_bins - 1);
      // guard the rounding of log at a bin edge
      while (b > 0 && r < d.bin_edges[static_cast<std::size_t>(b)]) --b;
      while (b + 1 < s.n_bins && r >= d.bin_edges[static_cast<std::size_t>(b) + 1]) ++b;
      ++d.bin_count[static_cast<std::size_t>(b)];
    }
  }
  for (int c = 0; c < 4; ++c)
    d.class_fraction[static_cast<std::size_t>(c)] =
        d.n_open > 0 ? static_cast<double>(d.class_count[static_cast<std::size_t>(c)]) /
                           static_cast<double>(d.n_open)
                        : 0.0;
  return d;
}

}  // namespace drilos::core
