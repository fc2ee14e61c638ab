// The shipped-style synthetic experiment: draws with the target moments, determinism, and
// the reduction of 40 + 40 generated samples back to paper Table 2.
#include "drilos/calib/synthesis.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <cstdio>
#include <unistd.h>

#include "drilos/calib/experiment.hpp"

namespace fs = std::filesystem;
using namespace drilos::calib;

namespace {

std::vector<MacroParameters> table2_empirical() {
  const auto rows = read_empirical_csv(fs::path(DRILOS_SOURCE_DIR) / "data/empirical_table2.csv");
  return {find_row(rows, "empirical", "matrix", "table2"), find_row(rows, "empirical", "coated", "table2")};
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST(Synthesis, DrawsHaveTheTargetSampleMeanAndSdExactlyAndContinuousCurves) {
  const auto targets = table2_empirical();
  SynthesisSettings s;
  for (const auto& t : targets) {
    const auto d = draw_samples(t, s, 0);
    ASSERT_EQ(d.size(), 40u);
    double m[3] = {}, ss[3] = {};
    for (const auto& x : d) {
      m[0] += x.a; m[1] += x.b; m[2] += x.c;
      EXPECT_GT(x.a, 0); EXPECT_GT(x.b, 0); EXPECT_GT(x.c, 0);
      EXPECT_NEAR(x.a * x.x_star, x.b * x.x_star + x.c, 1e-12);  // continuous at x*
    }
    for (auto& v : m) v /= 40.0;
    for (const auto& x : d) {
      ss[0] += (x.a - m[0]) * (x.a - m[0]);
      ss[1] += (x.b - m[1]) * (x.b - m[1]);
      ss[2] += (x.c - m[2]) * (x.c - m[2]);
    }
    const double target_mean[3] = {t.a, t.b, t.c}, target_se[3] = {t.se_a, t.se_b, t.se_c};
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(m[k], target_mean[k], 1e-9 * target_mean[k]);
      EXPECT_NEAR(std::sqrt(ss[k] / 39.0) / std::sqrt(40.0), target_se[k], 1e-6 * target_se[k]);
    }
  }
}

TEST(Synthesis, SameSeedGivesIdenticalFilesAndAnotherSeedDoesNot) {
  auto targets = table2_empirical();
  SynthesisSettings s;
  s.n_samples = 4;
  s.max_suction_Pa = 6000;
  const fs::path d1 = fs::temp_directory_path() / ("drilos_synth_a_" + std::to_string(::getpid()));
  const fs::path d2 = fs::temp_directory_path() / ("drilos_synth_b_" + std::to_string(::getpid()));
  synthesize_experiment(d1, {targets[0]}, s);
  synthesize_experiment(d2, {targets[0]}, s);
  EXPECT_EQ(slurp(d1 / "laser/matrix_03.csv"), slurp(d2 / "laser/matrix_03.csv"));
  EXPECT_EQ(slurp(d1 / "tensiometer/matrix_03.csv"), slurp(d2 / "tensiometer/matrix_03.csv"));
  EXPECT_NE(slurp(d1 / "laser/matrix_03.csv").find("# SYNTHETIC"), std::string::npos);
  s.seed += 1;
  synthesize_experiment(d2, {targets[0]}, s);
  EXPECT_NE(slurp(d1 / "laser/matrix_03.csv"), slurp(d2 / "laser/matrix_03.csv"));
  fs::remove_all(d1);
  fs::remove_all(d2);
}

TEST(Synthesis, ShippedExampleExperimentIsExactlyWhatTheSeededGeneratorWrites) {
  const auto targets = table2_empirical();
  const fs::path dir = fs::temp_directory_path() / ("drilos_synth_full_" + std::to_string(::getpid()));
  synthesize_experiment(dir, targets, SynthesisSettings{});
  const fs::path shipped = fs::path(DRILOS_SOURCE_DIR) / "data/synthetic_experiment";
  int n_files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), dir);
    ASSERT_TRUE(fs::exists(shipped / rel)) << rel;
    EXPECT_EQ(slurp(entry.path()), slurp(shipped / rel)) << rel;
    ++n_files;
  }
  EXPECT_EQ(n_files, 2 + 2 * 80);
  fs::remove_all(dir);
}

TEST(Synthesis, FortyPlusFortySyntheticSamplesReduceToTable2WithinOneStandardError) {
  // The shipped example experiment (laser 0.003 mm quantisation + noise, 10 Hz; tensiometer
  // 0.2 Hz with a clock offset): process every sample, average per treatment.
  const auto targets = table2_empirical();
  const fs::path dir = fs::path(DRILOS_SOURCE_DIR) / "data/synthetic_experiment";
  const auto truth = read_truth_csv(dir / "truth.csv");
  const auto manifest = read_manifest(dir / "manifest.csv");
  ASSERT_EQ(manifest.size(), 80u);
  std::vector<SampleResult> results;
  for (const auto& e : manifest) results.push_back(process_sample(e, ProcessingSettings{}));
  // Each sample's fit against its drawn truth: within 4 of its standard errors (corrected
  // for the moving average) plus 2 % of the sample-to-sample spread sd = se sqrt(40) for the
  // systematic part (0.2 Hz interpolation across the start of the ramp, rounded kink)
  double worst[3] = {};
  for (std::size_t i = 0; i < results.size(); ++i) {
    const auto& f = results[i].fit;
    const auto& want = targets[i < 40 ? 0 : 1];
    const double sd[3] = {want.se_a * std::sqrt(40.0), want.se_b * std::sqrt(40.0), want.se_c * std::sqrt(40.0)};
    const double err[3] = {std::abs(f.a - truth[i].a) / sd[0], std::abs(f.b - truth[i].b) / sd[1],
                           std::abs(f.c - truth[i].c) / sd[2]};
    for (int k = 0; k < 3; ++k) {
      worst[k] = std::max(worst[k], err[k]);
      const double se = k == 0 ? f.se_a : (k == 1 ? f.se_b : f.se_c);
      EXPECT_LT(err[k] * sd[k], 4 * se + 0.02 * sd[k]) << results[i].sample << " parameter " << "abc"[k];
    }
  }
  std::printf("worst per-sample error / population sd: a %.4f, b %.4f, c %.4f\n", worst[0], worst[1], worst[2]);
  const auto summary = summarize(results, "synthetic");
  ASSERT_EQ(summary.size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) {
    const auto& got = summary[t];
    const auto& want = targets[t];
    EXPECT_EQ(got.treatment, want.treatment);
    EXPECT_EQ(got.n_samples, 40);
    // Means within one Table-2 standard error; standard errors within 10 %
    EXPECT_LT(std::abs(got.a - want.a), want.se_a) << want.treatment;
    EXPECT_LT(std::abs(got.b - want.b), want.se_b) << want.treatment;
    EXPECT_LT(std::abs(got.c - want.c), want.se_c) << want.treatment;
    EXPECT_NEAR(got.se_a / want.se_a, 1.0, 0.1) << want.treatment;
    EXPECT_NEAR(got.se_b / want.se_b, 1.0, 0.1) << want.treatment;
    EXPECT_NEAR(got.se_c / want.se_c, 1.0, 0.1) << want.treatment;
    std::printf("%s: a %.4g (Table 2 %.4g, se %.3g), b %.4g (%.4g, %.3g), c %.4g (%.4g, %.3g), x* %.0f +- %.0f Pa\n",
                got.treatment.c_str(), got.a, want.a, want.se_a, got.b, want.b, want.se_b, got.c, want.c,
                want.se_c, got.x_star, got.se_x_star);
  }
}
