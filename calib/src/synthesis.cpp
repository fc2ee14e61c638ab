// SYNTHETIC drainage experiments (see synthesis.hpp): per-sample macro parameters drawn
// around a table's means, then the laser and tensiometer records of a sand-box run.
#include "drilos/calib/synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "drilos/base/csv_table.hpp"
#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"

namespace drilos::calib {
namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

// Positive values exp(t z_i) transformed to sample mean `mean` and sample sd `sd` exactly:
// t is found by bisection on the sample coefficient of variation (increasing in t), then
// the values are scaled to the mean.
std::vector<double> moment_matched_lognormal(const std::vector<double>& z, double mean, double sd,
                                             const std::string& what) {
  const double cv_target = sd / mean;
  auto values = [&](double t) {
    std::vector<double> u(z.size());
    for (std::size_t i = 0; i < z.size(); ++i) u[i] = std::exp(t * z[i]);
    return u;
  };
  auto cv = [&](double t) {
    const auto u = values(t);
    return sd_of(u) / mean_of(u);
  };
  double lo = 0.0, hi = 1.0;
  while (cv(hi) < cv_target && hi < 64) hi *= 2;
  if (cv(hi) < cv_target)
    fail("synthesis", what, "coefficient of variation " + std::to_string(cv_target),
         "one reachable by a log-normal sample");
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (cv(mid) < cv_target ? lo : hi) = mid;
  }
  auto u = values(0.5 * (lo + hi));
  const double scale = mean / mean_of(u);
  for (auto& x : u) x *= scale;
  return u;
}

// Decimal places needed to print multiples of `resolution` exactly.
int decimals_for(double resolution) {
  return std::max(0, static_cast<int>(std::ceil(-std::log10(resolution) - 1e-9)));
}

double quantise(double v, double resolution) { return std::round(v / resolution) * resolution; }

// Suction of the sand box at laser time t [s]: held at 0, then a linear ramp (the laser
// record stops at max_suction_Pa; the ramp goes on for the last tensiometer reading).
double suction_at(double t, const SynthesisSettings& s) {
  return std::max(s.ramp_rate_Pa_per_s * (t - s.hold_s), 0.0);
}

}  // namespace

std::vector<SyntheticSample> draw_samples(const MacroParameters& target, const SynthesisSettings& s,
                                          std::uint64_t stream) {
  const int n = s.n_samples;
  if (n < 3) fail("synthesis", "n_samples", std::to_string(n), ">= 3");
  if (!(target.a > 0 && target.b > 0 && target.c > 0 && target.se_a > 0 && target.se_b > 0 &&
        target.se_c > 0))
    fail("synthesis", "treatment '" + target.treatment + "'", "non-positive mean or se",
         "a, b, c and their standard errors > 0");
  if (!(std::abs(s.corr_a_c) <= 1.0)) fail("synthesis", "corr_a_c", std::to_string(s.corr_a_c), "in [-1, 1]");
  const double root_n = std::sqrt(static_cast<double>(n));
  const double lo = s.min_segment_Pa, hi = s.max_suction_Pa - s.min_segment_Pa;
  for (int attempt = 0; attempt < s.max_attempts; ++attempt) {
    Rng rng(derive_seed(s.seed, stream * 1000003ull + static_cast<std::uint64_t>(attempt)));
    // Normal scores: a and c correlated, b independent
    std::vector<double> za(static_cast<std::size_t>(n)), zb(za.size()), zc(za.size()), zh(za.size());
    for (std::size_t i = 0; i < za.size(); ++i) {
      za[i] = rng.normal();
      zb[i] = rng.normal();
      zc[i] = s.corr_a_c * za[i] + std::sqrt(1.0 - s.corr_a_c * s.corr_a_c) * rng.normal();
      zh[i] = rng.normal();
    }
    // Log-normal values with the exact target sample mean and sd = se sqrt(n)
    const auto a = moment_matched_lognormal(za, target.a, target.se_a * root_n, "a");
    const auto b = moment_matched_lognormal(zb, target.b, target.se_b * root_n, "b");
    const auto c = moment_matched_lognormal(zc, target.c, target.se_c * root_n, "c");
    // Continuous curves: x* = c / (a - b), inside the usable part of the ramp
    std::vector<SyntheticSample> out;
    bool ok = true;
    for (std::size_t i = 0; i < za.size() && ok; ++i) {
      SyntheticSample smp;
      char name[64];
      std::snprintf(name, sizeof name, "%s_%02zu", target.treatment.c_str(), i + 1);
      smp.sample = name;
      smp.treatment = target.treatment;
      smp.a = a[i];
      smp.b = b[i];
      smp.c = c[i];
      smp.x_star = a[i] > b[i] ? c[i] / (a[i] - b[i]) : -1.0;
      smp.initial_height_mm = std::round((s.initial_height_mm + s.initial_height_sd_mm * zh[i]) * 100.0) / 100.0;
      ok = smp.x_star >= lo && smp.x_star <= hi && smp.initial_height_mm > 0;
      out.push_back(smp);
    }
    if (ok) return out;
  }
  fail("synthesis", "treatment '" + target.treatment + "'",
       std::to_string(s.max_attempts) + " draws with a breakpoint x* = c / (a - b) outside [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "] Pa",
       "a longer ramp (max_suction_Pa) or a smaller min_segment_Pa");
}

std::vector<SyntheticSample> synthesize_experiment(const std::filesystem::path& dir,
                                                   const std::vector<MacroParameters>& targets,
                                                   const SynthesisSettings& s) {
  if (!(s.laser_rate_Hz > 0 && s.tensiometer_period_s > 0 && s.ramp_rate_Pa_per_s > 0 &&
        s.max_suction_Pa > 0 && s.laser_resolution_mm > 0 && s.tensiometer_resolution_Pa > 0 &&
        s.hold_s >= 0 && s.laser_noise_mm >= 0 && s.tensiometer_noise_Pa >= 0))
    fail("synthesis", "settings", "a non-positive rate, resolution or range, or a negative noise",
         "positive rates, resolutions and ranges, noise >= 0");
  std::filesystem::create_directories(dir / "laser");
  std::filesystem::create_directories(dir / "tensiometer");
  const std::string label = "SYNTHETIC data (not measured): drilos-experiment --synthesize, seed " +
                            std::to_string(s.seed);
  std::vector<SyntheticSample> all;
  for (std::size_t ti = 0; ti < targets.size(); ++ti) {
    auto drawn = draw_samples(targets[ti], s, ti);
    all.insert(all.end(), drawn.begin(), drawn.end());
  }
  // Record length: hold plus the whole ramp
  const double t_end = s.hold_s + s.max_suction_Pa / s.ramp_rate_Pa_per_s;
  const auto n_scans = static_cast<std::size_t>(std::floor(t_end * s.laser_rate_Hz + 1e-9)) + 1;
  const int h_dec = decimals_for(s.laser_resolution_mm);
  const int p_dec = decimals_for(s.tensiometer_resolution_Pa);
  std::ostringstream manifest, truth;
  manifest << "# " << label << "\nsample,treatment,laser,tensiometer,initial_height_mm,clock_offset_s\n";
  truth << "# " << label << "\n# per-sample truth drawn by the generator\n"
        << "sample,treatment,a_per_Pa,b_per_Pa,c,x_star_Pa,initial_height_mm\n";
  truth.precision(12);
  char buf[128];
  for (std::size_t g = 0; g < all.size(); ++g) {
    const SyntheticSample& smp = all[g];
    Rng rng(derive_seed(s.seed, 7000000ull + g));
    // Laser: surface height of a sample whose true strain follows the two segments
    std::ostringstream laser;
    laser << "# " << label << "\n# sample " << smp.sample << ": laser, one height per scan, "
          << s.laser_rate_Hz << " Hz\ntime_s,height_mm\n";
    for (std::size_t k = 0; k < n_scans; ++k) {
      const double t = static_cast<double>(k) / s.laser_rate_Hz;
      const double p = suction_at(t, s);
      const double eps = p < smp.x_star ? smp.a * p : smp.b * p + smp.c;
      const double dh = smp.initial_height_mm * (std::exp(-eps) - 1.0);  // ε = ln(h0 / h)
      const double z = quantise(s.laser_zero_mm + dh + s.laser_noise_mm * rng.normal(), s.laser_resolution_mm);
      std::snprintf(buf, sizeof buf, "%.10g,%.*f\n", t, h_dec, z);
      laser << buf;
    }
    // Tensiometer: its own clock, t_laser = t_tensiometer + clock_offset_s
    std::ostringstream tens;
    tens << "# " << label << "\n# sample " << smp.sample << ": tensiometer, every "
         << s.tensiometer_period_s << " s\ntime_s,pressure_head_Pa\n";
    const double t_first = std::ceil((-s.clock_offset_s) / s.tensiometer_period_s) * s.tensiometer_period_s + 0.0;
    for (int k = 0;; ++k) {
      const double tt = t_first + k * s.tensiometer_period_s;
      if (tt + s.clock_offset_s > t_end + s.tensiometer_period_s) break;
      const double p = quantise(suction_at(tt + s.clock_offset_s, s) + s.tensiometer_noise_Pa * rng.normal(),
                                s.tensiometer_resolution_Pa);
      std::snprintf(buf, sizeof buf, "%.10g,%.*f\n", tt, p_dec, p);
      tens << buf;
    }
    write_text_atomic(dir / "laser" / (smp.sample + ".csv"), laser.str());
    write_text_atomic(dir / "tensiometer" / (smp.sample + ".csv"), tens.str());
    std::snprintf(buf, sizeof buf, "%.2f", smp.initial_height_mm);
    manifest << smp.sample << ',' << smp.treatment << ",laser/" << smp.sample << ".csv,tensiometer/"
             << smp.sample << ".csv," << buf << ',' << s.clock_offset_s << '\n';
    truth << smp.sample << ',' << smp.treatment << ',' << smp.a << ',' << smp.b << ',' << smp.c << ','
          << smp.x_star << ',' << smp.initial_height_mm << '\n';
  }
  write_text_atomic(dir / "truth.csv", truth.str());
  write_text_atomic(dir / "manifest.csv", manifest.str());
  return all;
}

}  // namespace drilos::calib

namespace drilos::calib {

std::vector<SyntheticSample> read_truth_csv(const std::filesystem::path& path) {
  const auto t = CsvTable::read(path);
  const int cs = t.require("sample"), ct = t.require("treatment"), ca = t.require("a_per_Pa"),
            cb = t.require("b_per_Pa"), cc = t.require("c"), cx = t.require("x_star_Pa"),
            ch = t.require("initial_height_mm");
  std::vector<SyntheticSample> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    out.push_back({t.text(r, cs), t.text(r, ct), t.number(r, ca), t.number(r, cb), t.number(r, cc),
                   t.number(r, cx), t.number(r, ch)});
  return out;
}

}  // namespace drilos::calib
