// Experiment processing: true strain (Eq. 7), moving average, clock alignment, file
// readers and their errors, one sample end to end.
#include "drilos/calib/experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <functional>
#include <algorithm>
#include <unistd.h>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"

namespace fs = std::filesystem;
using namespace drilos::calib;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("drilos_calib_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const drilos::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TrueStrain, ShrinkageOfHalfAMillimetreOnTenIsLnOfTenOverNineAndAHalf) {
  // Hand-computed: e = -0.5 / 10 = -0.05, ε = -ln(0.95) = ln(10 / 9.5) = 0.0512932943875505
  EXPECT_NEAR(true_strain(-0.5, 10.0), 0.0512932943875505, 1e-15);
  // Swelling gives negative strain: e = +0.2 / 10, ε = -ln(1.02) = -0.0198026272961797
  EXPECT_NEAR(true_strain(0.2, 10.0), -0.0198026272961797, 1e-15);
  EXPECT_EQ(true_strain(0.0, 10.0), 0.0);
  // Small strains: ε ≈ -e
  EXPECT_NEAR(true_strain(-1e-4, 10.0), 1e-5, 1e-10);
  EXPECT_THROW(true_strain(-10.0, 10.0), drilos::Error);  // nothing left of the sample
  EXPECT_THROW(true_strain(0.0, 0.0), drilos::Error);
}

TEST(MovingAverage, CentredWindowOfThreeMatchesHandComputedMeans) {
  const std::vector<double> v{1, 2, 4, 8, 16};
  const auto m = moving_average(v, 3);
  ASSERT_EQ(m.size(), 3u);
  EXPECT_DOUBLE_EQ(m[0], 7.0 / 3.0);
  EXPECT_DOUBLE_EQ(m[1], 14.0 / 3.0);
  EXPECT_DOUBLE_EQ(m[2], 28.0 / 3.0);
  const auto m5 = moving_average(v, 5);
  ASSERT_EQ(m5.size(), 1u);
  EXPECT_DOUBLE_EQ(m5[0], 31.0 / 5.0);
  EXPECT_EQ(moving_average(v, 1), v);
  EXPECT_THROW(moving_average(v, 4), drilos::Error);  // even window has no centre
  EXPECT_THROW(moving_average(v, 7), drilos::Error);  // longer than the data
}

TEST(ClockAlignment, OffsetTensiometerAt0p2HzInterpolatesLinearRampAtLaserTimes) {
  // Laser at 10 Hz on its clock, 0..30 s; tensiometer every 5 s on a clock that lags by
  // 2.5 s: the reading at tensiometer time t_T is the suction at laser time t_T + 2.5 s.
  const double offset = 2.5, rate = 50.0;  // [s], [Pa/s]
  LaserSeries laser;
  for (int k = 0; k <= 300; ++k) {
    laser.time.push_back(0.1 * k);
    laser.height.push_back(1.0);
  }
  TensiometerSeries tens;
  for (int k = 0; k <= 6; ++k) {
    tens.time.push_back(5.0 * k);
    tens.pressure_head.push_back(rate * (5.0 * k + offset));
  }
  const auto al = align_clocks(laser, tens, offset);
  // Overlap on the laser clock: [2.5, 30] s
  ASSERT_FALSE(al.time.empty());
  EXPECT_NEAR(al.time.front(), 2.5, 1e-12);
  EXPECT_NEAR(al.time.back(), 30.0, 1e-12);
  EXPECT_EQ(al.time.size(), 276u);
  for (std::size_t i = 0; i < al.time.size(); ++i) EXPECT_NEAR(al.pressure_head[i], rate * al.time[i], 1e-9);
  // Ignoring the offset shifts every pressure by rate * offset = 125 Pa
  const auto wrong = align_clocks(laser, tens, 0.0);
  EXPECT_NEAR(wrong.pressure_head[50] - rate * wrong.time[50], rate * offset, 1e-9);
  // A window cuts the overlap
  const auto win = align_clocks(laser, tens, offset, 10.0, 20.0);
  EXPECT_NEAR(win.time.front(), 10.0, 1e-12);
  EXPECT_NEAR(win.time.back(), 20.0, 1e-12);
  // Records that never overlap
  EXPECT_NE(error_of([&] { align_clocks(laser, tens, 1000.0); }).find("no overlap"), std::string::npos);
}

TEST(ExperimentFiles, LaserProfileColumnsAverageTheirValidPoints) {
  const fs::path d = temp_dir("profile");
  write(d / "laser.csv",
        "# three-point profiles, one missing point\n"
        "time_s,z000_mm,z001_mm,z002_mm\n"
        "0.0,1.0,2.0,3.0\n"
        "0.1,1.5,,2.5\n");
  const auto s = read_laser_csv(d / "laser.csv");
  ASSERT_EQ(s.height.size(), 2u);
  EXPECT_DOUBLE_EQ(s.height[0], 2.0);
  EXPECT_DOUBLE_EQ(s.height[1], 2.0);
  fs::remove_all(d);
}

TEST(ExperimentFiles, MissingColumnsAndBadValuesNameFileLineAndColumn) {
  const fs::path d = temp_dir("bad");
  write(d / "tens.csv", "time_s,pressure_kPa\n0,1\n5,2\n");
  std::string msg = error_of([&] { read_tensiometer_csv(d / "tens.csv"); });
  EXPECT_NE(msg.find("tens.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("pressure_head_Pa"), std::string::npos) << msg;
  write(d / "laser.csv", "t,height_mm\n0,1\n0.1,1\n");
  msg = error_of([&] { read_laser_csv(d / "laser.csv"); });
  EXPECT_NE(msg.find("time_s"), std::string::npos) << msg;
  write(d / "laser2.csv", "time_s,height_mm\n0,1\n0.1,abc\n");
  msg = error_of([&] { read_laser_csv(d / "laser2.csv"); });
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("height_mm"), std::string::npos) << msg;
  write(d / "laser3.csv", "time_s,height_mm\n0,1\n0,1\n");
  msg = error_of([&] { read_laser_csv(d / "laser3.csv"); });
  EXPECT_NE(msg.find("strictly increasing"), std::string::npos) << msg;
  write(d / "manifest.csv", "sample,treatment,laser,initial_height_mm\nm1,matrix,l.csv,10\n");
  msg = error_of([&] { read_manifest(d / "manifest.csv"); });
  EXPECT_NE(msg.find("tensiometer"), std::string::npos) << msg;
  write(d / "manifest2.csv", "sample,treatment,laser,tensiometer,initial_height_mm\nm1,matrix,l.csv,t.csv,-3\n");
  msg = error_of([&] { read_manifest(d / "manifest2.csv"); });
  EXPECT_NE(msg.find("initial_height_mm"), std::string::npos) << msg;
  fs::remove_all(d);
}

TEST(ProcessSample, NoiseFreeSampleRecoversItsMacroParameters) {
  // A continuous curve sampled like the experiment: 10 Hz laser, 0.2 Hz tensiometer with a
  // 3 s clock offset, 5 s hold, ramp of 50 Pa/s to 8000 Pa; h0 = 10 mm.
  const double a = 2.36e-5, b = 1.38e-6, xs = 1700.0, c = (a - b) * xs, h0 = 10.0, off = 3.0;
  auto suction = [](double t) { return std::clamp(50.0 * (t - 5.0), 0.0, 8000.0); };
  LaserSeries laser;
  laser.source = "laser";
  for (int k = 0; k <= 1630; ++k) {  // laser stops at 163 s, before the ramp ends
    const double t = 0.1 * k, p = suction(t);
    const double eps = p < xs ? a * p : b * p + c;
    laser.time.push_back(t);
    laser.height.push_back(3.0 + h0 * (std::exp(-eps) - 1.0));
  }
  TensiometerSeries tens;
  tens.source = "tens";
  for (int k = 0; k <= 34; ++k) {
    tens.time.push_back(5.0 * k);
    tens.pressure_head.push_back(suction(5.0 * k + off));
  }
  ManifestEntry e;
  e.sample = "m1";
  e.treatment = "matrix";
  e.initial_height_mm = h0;
  e.clock_offset_s = off;
  ProcessingSettings ps;
  ps.moving_average_window = 1;
  const auto r = process_sample(e, laser, tens, ps);
  // Exact up to the interpolation across the ramp's start (one tensiometer interval)
  EXPECT_NEAR(r.fit.a, a, 2e-3 * a);
  EXPECT_NEAR(r.fit.b, b, 1e-6 * b);
  EXPECT_NEAR(r.fit.c, c, 1e-6 * c);
  EXPECT_NEAR(r.fit.x_star, xs, 1.0);
  // With the moving average (11 scans = 55 Pa) the kink is rounded, the slopes barely move
  ps.moving_average_window = 11;
  const auto r11 = process_sample(e, laser, tens, ps);
  EXPECT_NEAR(r11.fit.a, a, 5e-3 * a);
  EXPECT_NEAR(r11.fit.b, b, 1e-3 * b);
  EXPECT_NEAR(r11.fit.x_star, xs, 5.0);
  // A tensiometer reading negative under suction, in hPa: the scale turns it into suction [Pa]
  TensiometerSeries neg = tens;
  for (auto& p : neg.pressure_head) p = -p / 100.0;
  ProcessingSettings ps_neg = ps;
  ps_neg.pressure_scale = -100.0;
  const auto rn = process_sample(e, laser, neg, ps_neg);
  EXPECT_NEAR(rn.fit.b, r11.fit.b, 1e-12 * b);
  EXPECT_NEAR(rn.fit.x_star, r11.fit.x_star, 1e-9 * xs);
  // Ignoring the clock offset reads each pressure 3 s late: x* appears 50 Pa/s * 3 s higher
  e.clock_offset_s = 0.0;
  const auto r0 = process_sample(e, laser, tens, ps);
  EXPECT_GT(r0.fit.x_star - xs, 100.0);
}

TEST(ProcessSample, SmoothedCurveStandardErrorsMatchMonteCarloOverLaserNoise) {
  // 200 replicates of one sample with white laser noise (0.002 mm): the spread of b and c
  // over the replicates against the standard errors process_sample reports after an
  // 11-scan moving average (OLS se scaled by sqrt(11) for the correlated residuals).
  const double a = 4.46e-6, b = 3.57e-7, xs = 3000.0, c = (a - b) * xs, h0 = 10.0;
  auto suction = [](double t) { return std::max(50.0 * (t - 5.0), 0.0); };
  TensiometerSeries tens;
  tens.source = "tens";
  for (int k = 0; k <= 40; ++k) {
    tens.time.push_back(5.0 * k);
    tens.pressure_head.push_back(suction(5.0 * k));
  }
  ManifestEntry e;
  e.sample = "c1";
  e.treatment = "coated";
  e.initial_height_mm = h0;
  e.clock_offset_s = 0.0;
  const ProcessingSettings ps;  // window 11
  drilos::Rng rng(21);
  const int reps = 200;
  double sum[2][2] = {}, se_sum[2] = {};
  LaserSeries laser;
  laser.source = "laser";
  for (int r = 0; r < reps; ++r) {
    laser.time.clear();
    laser.height.clear();
    for (int k = 0; k <= 1800; ++k) {
      const double t = 0.1 * k, p = suction(t);
      const double eps = p < xs ? a * p : b * p + c;
      laser.time.push_back(t);
      laser.height.push_back(3.0 + h0 * (std::exp(-eps) - 1.0) + 0.002 * rng.normal());
    }
    const auto res = process_sample(e, laser, tens, ps);
    const double v[2] = {res.fit.b, res.fit.c};
    const double s[2] = {res.fit.se_b, res.fit.se_c};
    for (int k = 0; k < 2; ++k) {
      sum[k][0] += v[k];
      sum[k][1] += v[k] * v[k];
      se_sum[k] += s[k];
    }
  }
  for (int k = 0; k < 2; ++k) {
    const double m = sum[k][0] / reps;
    const double mc = std::sqrt(sum[k][1] / reps - m * m);
    std::printf("%s: Monte-Carlo sd %.4g, mean se %.4g, ratio %.3f\n", k ? "c" : "b", mc, se_sum[k] / reps,
                se_sum[k] / reps / mc);
    EXPECT_NEAR(se_sum[k] / reps / mc, 1.0, 0.25) << (k ? "c" : "b");
  }
}
