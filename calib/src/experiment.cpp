// Drainage-experiment processing: read the two sensors, put them on one clock, convert
// heights to true strain (seed Eq. 7), smooth, fit the two segments, average per treatment.
#include "drilos/calib/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "drilos/base/csv_table.hpp"
#include "drilos/base/atomic_file.hpp"
#include "drilos/base/error.hpp"
#include "format.hpp"

namespace drilos::calib {
namespace {

using detail::num;

// Times must increase strictly (a sensor clock never runs backwards or repeats a stamp).
void require_increasing(const CsvTable& t, int col, const std::vector<double>& time) {
  for (std::size_t i = 1; i < time.size(); ++i)
    if (!(time[i] > time[i - 1]))
      t.fail_at(i, col, num(time[i]) + " after " + num(time[i - 1]), "strictly increasing times");
}

}  // namespace

LaserSeries read_laser_csv(const std::filesystem::path& path) {
  const auto t = CsvTable::read(path);
  LaserSeries s;
  s.source = path.string();
  // Columns: time_s, then height_mm or a profile of several columns
  const int c_time = t.require("time_s");
  std::vector<int> heights;
  const int c_height = t.find("height_mm");
  if (c_height >= 0) {
    heights.push_back(c_height);
  } else {
    for (int i = 0; i < static_cast<int>(t.header.size()); ++i)
      if (i != c_time) heights.push_back(i);
    if (heights.size() < 2)
      fail(s.source, "header", std::to_string(t.header.size()) + " columns",
           "time_s and height_mm, or time_s and the profile columns (>= 2) [mm]");
  }
  if (t.rows.size() < 2) fail(s.source, "", std::to_string(t.rows.size()) + " scans", ">= 2 scans");
  s.time.reserve(t.rows.size());
  s.height.reserve(t.rows.size());
  // One height per scan: the mean of the profile's valid points
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    s.time.push_back(t.number(r, c_time));
    double sum = 0;
    int n = 0;
    for (int c : heights) {
      if (heights.size() > 1 && t.empty(r, c)) continue;  // missing profile point
      sum += t.number(r, c);
      ++n;
    }
    if (n == 0) t.fail_at(r, heights.front(), "a profile without any point", "at least one height");
    s.height.push_back(sum / n);
  }
  require_increasing(t, c_time, s.time);
  return s;
}

TensiometerSeries read_tensiometer_csv(const std::filesystem::path& path) {
  const auto t = CsvTable::read(path);
  TensiometerSeries s;
  s.source = path.string();
  const int c_time = t.require("time_s");
  const int c_p = t.require("pressure_head_Pa");
  if (t.rows.size() < 2) fail(s.source, "", std::to_string(t.rows.size()) + " readings", ">= 2 readings");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    s.time.push_back(t.number(r, c_time));
    s.pressure_head.push_back(t.number(r, c_p));
  }
  require_increasing(t, c_time, s.time);
  return s;
}

AlignedSeries align_clocks(const LaserSeries& laser, const TensiometerSeries& tensiometer,
                           double clock_offset_s, double t_start, double t_end) {
  if (!std::isfinite(clock_offset_s))
    fail(tensiometer.source, "clock offset", num(clock_offset_s), "a finite offset [s]");
  // Overlap of the two records on the laser clock, cut to [t_start, t_end]
  const double t0 = std::max({laser.time.front(), tensiometer.time.front() + clock_offset_s, t_start});
  const double t1 = std::min({laser.time.back(), tensiometer.time.back() + clock_offset_s, t_end});
  AlignedSeries out;
  if (!(t0 < t1))
    fail(laser.source, "clock alignment",
         "no overlap: laser " + num(laser.time.front()) + ".." + num(laser.time.back()) +
             " s, tensiometer " + num(tensiometer.time.front() + clock_offset_s) + ".." +
             num(tensiometer.time.back() + clock_offset_s) + " s on the laser clock (offset " +
             num(clock_offset_s) + " s), window " + num(t_start) + ".." + num(t_end) + " s",
         "overlapping records");
  // Linear interpolation of the pressure head at each scan time inside the overlap
  std::size_t j = 0;  // tensiometer interval [j, j+1] holding the current scan
  const std::size_t m = tensiometer.time.size();
  for (std::size_t i = 0; i < laser.time.size(); ++i) {
    const double t = laser.time[i];
    if (t < t0 || t > t1) continue;
    const double tt = t - clock_offset_s;  // scan time on the tensiometer clock
    while (j + 2 < m && tensiometer.time[j + 1] < tt) ++j;
    const double ta = tensiometer.time[j], tb = tensiometer.time[j + 1];
    const double w = std::clamp((tt - ta) / (tb - ta), 0.0, 1.0);
    out.time.push_back(t);
    out.pressure_head.push_back((1.0 - w) * tensiometer.pressure_head[j] + w * tensiometer.pressure_head[j + 1]);
    out.height.push_back(laser.height[i]);
  }
  return out;
}

double true_strain(double height_change_mm, double initial_height_mm) {
  if (!(initial_height_mm > 0))
    fail("", "true strain", "initial height " + num(initial_height_mm) + " mm", "> 0");
  const double e = height_change_mm / initial_height_mm;  // engineering strain, Δh / h0
  if (!(1.0 + e > 0))
    fail("", "true strain", "height change " + num(height_change_mm) + " mm of a " +
                                num(initial_height_mm) + " mm sample",
         "a remaining height > 0");
  return -std::log1p(e);  // seed Eq. 7, ε = ln(1 + e), sign flipped: compression positive
}

std::vector<double> moving_average(std::span<const double> v, int window) {
  if (window < 1 || window % 2 == 0)
    fail("", "moving average window", std::to_string(window), "an odd number of points >= 1");
  const std::size_t w = static_cast<std::size_t>(window);
  if (v.size() < w)
    fail("", "moving average", std::to_string(v.size()) + " points",
         ">= the window of " + std::to_string(window));
  std::vector<double> out(v.size() - w + 1);
  // Direct sum per window (O(n window), no running-sum drift)
  for (std::size_t j = 0; j < out.size(); ++j) {
    double sum = 0;
    for (std::size_t k = 0; k < w; ++k) sum += v[j + k];
    out[j] = sum / static_cast<double>(w);
  }
  return out;
}

std::vector<ManifestEntry> read_manifest(const std::filesystem::path& path) {
  const auto t = CsvTable::read(path);
  const std::filesystem::path dir = path.parent_path();
  const int c_sample = t.require("sample"), c_treat = t.require("treatment"),
            c_laser = t.require("laser"), c_tens = t.require("tensiometer"),
            c_h0 = t.require("initial_height_mm");
  const int c_off = t.find("clock_offset_s"), c_t0 = t.find("t_start_s"), c_t1 = t.find("t_end_s");
  std::vector<ManifestEntry> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    ManifestEntry e;
    e.sample = t.text(r, c_sample);
    e.treatment = t.text(r, c_treat);
    if (e.sample.empty()) t.fail_at(r, c_sample, "an empty field", "a sample name");
    if (e.treatment.empty()) t.fail_at(r, c_treat, "an empty field", "a treatment name");
    for (const auto& prev : out)
      if (prev.sample == e.sample) t.fail_at(r, c_sample, "'" + e.sample + "' again", "unique sample names");
    auto rel = [&](int c) {
      std::filesystem::path p = t.text(r, c);
      if (p.empty()) t.fail_at(r, c, "an empty field", "a file path");
      return p.is_absolute() ? p : dir / p;
    };
    e.laser = rel(c_laser);
    e.tensiometer = rel(c_tens);
    e.initial_height_mm = t.number(r, c_h0);
    if (!(e.initial_height_mm > 0)) t.fail_at(r, c_h0, num(e.initial_height_mm), "a height > 0 mm");
    if (c_off >= 0 && !t.empty(r, c_off)) e.clock_offset_s = t.number(r, c_off);
    if (c_t0 >= 0 && !t.empty(r, c_t0)) e.t_start_s = t.number(r, c_t0);
    if (c_t1 >= 0 && !t.empty(r, c_t1)) e.t_end_s = t.number(r, c_t1);
    out.push_back(std::move(e));
  }
  if (out.empty()) fail(path.string(), "", "no samples", "at least one row");
  return out;
}

SampleResult process_sample(const ManifestEntry& entry, const LaserSeries& laser,
                            const TensiometerSeries& tensiometer, const ProcessingSettings& settings) {
  SampleResult out;
  out.sample = entry.sample;
  out.treatment = entry.treatment;
  const std::string where = "sample '" + entry.sample + "'";
  // Clocks: the sample's own offset, else the default
  const double offset = std::isnan(entry.clock_offset_s) ? settings.clock_offset_s : entry.clock_offset_s;
  if (!(std::isfinite(settings.pressure_scale) && settings.pressure_scale != 0.0))
    fail(tensiometer.source, "pressure scale", num(settings.pressure_scale), "a finite, non-zero factor");
  AlignedSeries al = align_clocks(laser, tensiometer, offset, entry.t_start_s, entry.t_end_s);
  for (auto& p : al.pressure_head) p *= settings.pressure_scale;  // to suction [Pa]
  const std::size_t n = al.time.size();
  const std::size_t need = static_cast<std::size_t>(std::max(settings.moving_average_window, 1)) +
                           2 * static_cast<std::size_t>(settings.fit.min_points_per_segment);
  if (n < need)
    fail(laser.source, where, std::to_string(n) + " scans inside the clock overlap",
         ">= " + std::to_string(need) + " (moving-average window plus both segments)");
  // Reference height: mean laser height over the first reference_window_s
  double sum = 0;
  int n_ref = 0;
  for (std::size_t i = 0; i < n && al.time[i] <= al.time[0] + settings.reference_window_s; ++i) {
    sum += al.height[i];
    ++n_ref;
  }
  out.reference_height_mm = sum / n_ref;
  // True strain per scan (Eq. 7), compression positive
  std::vector<double> strain(n);
  for (std::size_t i = 0; i < n; ++i)
    strain[i] = true_strain(al.height[i] - out.reference_height_mm, entry.initial_height_mm);
  // Moving average of the strain, paired with the pressure head at the window centre
  out.strain = moving_average(strain, settings.moving_average_window);
  const std::size_t half = static_cast<std::size_t>(settings.moving_average_window / 2);
  out.pressure_head.assign(al.pressure_head.begin() + static_cast<std::ptrdiff_t>(half),
                           al.pressure_head.begin() + static_cast<std::ptrdiff_t>(half + out.strain.size()));
  // Two-segment fit of strain against pressure head
  TwoSegmentSettings fs = settings.fit;
  fs.source = laser.source + ": " + where;
  out.fit = fit_two_segment(out.pressure_head, out.strain, fs);
  // The moving average correlates neighbouring residuals: w smoothed points carry about one
  // point's information, so the OLS standard errors are scaled by sqrt(w) (effective n / w)
  const double inflate = std::sqrt(static_cast<double>(settings.moving_average_window));
  out.fit.se_a *= inflate;
  out.fit.se_b *= inflate;
  out.fit.se_c *= inflate;
  out.fit.cov_bc *= inflate * inflate;
  out.fit.se_x_star *= inflate;
  // The reference height's own noise shifts every strain by one δ (var = s²_ref / (n_ref h0²)):
  // c moves by δ, a by δ Σx/Σx² over the first segment, x* = c / (a - b) accordingly
  if (n_ref > 1) {
    double ss = 0;
    for (int i = 0; i < n_ref; ++i) ss += (al.height[static_cast<std::size_t>(i)] - out.reference_height_mm) *
                                          (al.height[static_cast<std::size_t>(i)] - out.reference_height_mm);
    const double var_delta = ss / (n_ref - 1) / n_ref / (entry.initial_height_mm * entry.initial_height_mm);
    double sx = 0, sxx = 0;
    for (double x : out.pressure_head)
      if (x <= out.fit.x_left) {
        sx += x;
        sxx += x * x;
      }
    const double da = sxx > 0 ? sx / sxx : 0.0;  // ∂a/∂δ
    auto& f = out.fit;
    const double g = f.a - f.b;
    f.se_a = std::sqrt(f.se_a * f.se_a + da * da * var_delta);
    f.se_c = std::sqrt(f.se_c * f.se_c + var_delta);
    if (g != 0.0) {
      const double dx = 1.0 / g - f.c / (g * g) * da;  // ∂x*/∂δ
      f.se_x_star = std::sqrt(f.se_x_star * f.se_x_star + dx * dx * var_delta);
    }
  }
  return out;
}

SampleResult process_sample(const ManifestEntry& entry, const ProcessingSettings& settings) {
  return process_sample(entry, read_laser_csv(entry.laser), read_tensiometer_csv(entry.tensiometer),
                        settings);
}

std::vector<MacroParameters> summarize(const std::vector<SampleResult>& samples, const std::string& source) {
  std::vector<MacroParameters> out;
  std::vector<std::string> order;
  for (const auto& s : samples)
    if (std::find(order.begin(), order.end(), s.treatment) == order.end()) order.push_back(s.treatment);
  for (const auto& treat : order) {
    // Collect a, b, c, x* of this treatment's samples
    std::vector<double> v[4];
    for (const auto& s : samples)
      if (s.treatment == treat) {
        v[0].push_back(s.fit.a);
        v[1].push_back(s.fit.b);
        v[2].push_back(s.fit.c);
        v[3].push_back(s.fit.x_star);
      }
    const std::size_t n = v[0].size();
    double mean[4], se[4];
    // Mean and standard error of the mean, sd with n - 1
    for (int k = 0; k < 4; ++k) {
      double m = 0;
      for (double x : v[k]) m += x;
      m /= static_cast<double>(n);
      double ss = 0;
      for (double x : v[k]) ss += (x - m) * (x - m);
      mean[k] = m;
      se[k] = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n))
                    : std::numeric_limits<double>::quiet_NaN();
    }
    MacroParameters mp;
    mp.source = source;
    mp.treatment = treat;
    mp.n_samples = static_cast<int>(n);
    mp.a = mean[0]; mp.se_a = se[0];
    mp.b = mean[1]; mp.se_b = se[1];
    mp.c = mean[2]; mp.se_c = se[2];
    mp.x_star = mean[3]; mp.se_x_star = se[3];
    out.push_back(mp);
  }
  return out;
}

void write_samples_csv(const std::filesystem::path& path, const std::vector<SampleResult>& samples) {
  std::ostringstream out;
  out.precision(10);
  out << "sample,treatment,n_points,n_left,a_per_Pa,a_se_per_Pa,b_per_Pa,b_se_per_Pa,c,c_se,"
         "x_star_Pa,x_star_se_Pa,jump,rss,sigma,r2\n";
  for (const auto& s : samples) {
    const auto& f = s.fit;
    out << s.sample << ',' << s.treatment << ',' << f.n << ',' << f.n_left << ',' << f.a << ','
        << f.se_a << ',' << f.b << ',' << f.se_b << ',' << f.c << ',' << f.se_c << ',' << f.x_star
        << ',' << f.se_x_star << ',' << f.jump << ',' << f.rss << ',' << f.sigma << ',' << f.r2 << '\n';
  }
  write_text_atomic(path, out.str());
}

}  // namespace drilos::calib

namespace drilos::calib {

void write_curve_csv(const std::filesystem::path& path, const SampleResult& s) {
  std::ostringstream out;
  out.precision(10);
  out << "# sample " << s.sample << " (" << s.treatment << "): smoothed true strain and the two-segment fit\n"
      << "# a = " << s.fit.a << " 1/Pa, b = " << s.fit.b << " 1/Pa, c = " << s.fit.c << ", x* = " << s.fit.x_star
      << " Pa\npressure_head_Pa,strain,fit\n";
  for (std::size_t i = 0; i < s.strain.size(); ++i)
    out << s.pressure_head[i] << ',' << s.strain[i] << ',' << evaluate(s.fit, s.pressure_head[i]) << '\n';
  write_text_atomic(path, out.str());
}

}  // namespace drilos::calib
