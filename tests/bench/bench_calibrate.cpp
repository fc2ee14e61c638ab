// Benchmark of the calib stage: two-segment fits, experiment processing, forest prediction
// through the surrogate, and the full three-run inversion (issue 5 target: well under 1 s).
//   build/release/tests/bench/bench_calibrate
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <vector>

#include "drilos/base/random.hpp"
#include "drilos/calib/empirical.hpp"
#include "drilos/calib/experiment.hpp"
#include "drilos/calib/forest_surrogate.hpp"
#include "drilos/calib/inversion.hpp"
#include "drilos/calib/two_segment.hpp"
#include "drilos/ml/dataset.hpp"
#include "drilos/ml/forest.hpp"

using namespace drilos::calib;
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
double cpu_since(std::clock_t c) { return static_cast<double>(std::clock() - c) / CLOCKS_PER_SEC; }
}  // namespace

int main() {
  // Two-segment fit of an experiment-sized curve (1800 points)
  {
    drilos::Rng rng(1);
    std::vector<double> x(1800), f(1800);
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i] = 9000.0 * static_cast<double>(i) / 1800.0;
      f[i] = (x[i] < 1700 ? 2.36e-5 * x[i] : 1.38e-6 * x[i] + 0.0378) + 2e-4 * rng.normal();
    }
    const int reps = 2000;
    const auto t = Clock::now();
    const std::clock_t c = std::clock();
    double sink = 0;
    for (int r = 0; r < reps; ++r) sink += fit_two_segment(x, f).a;
    const double s = since(t), cs = cpu_since(c);
    std::printf("two-segment fit, 1800 points: %.0f fits/s CPU (%.1f us per fit; wall %.1f us) [checksum %.3g]\n",
                reps / cs, 1e6 * cs / reps, 1e6 * s / reps, sink / reps);
  }
  // Experiment processing of the shipped synthetic experiment (80 samples, read + fit)
  {
    const auto entries = read_manifest(std::string(DRILOS_SOURCE_DIR) + "/data/synthetic_experiment/manifest.csv");
    const auto t = Clock::now();
    std::vector<SampleResult> res;
    for (const auto& e : entries) res.push_back(process_sample(e, ProcessingSettings{}));
    const auto summary = summarize(res, "bench");
    const double s = since(t);
    std::printf("experiment processing: %zu samples in %.3f s (%.1f ms per sample, CSV reading included)\n",
                entries.size(), s, 1e3 * s / static_cast<double>(entries.size()));
  }
  // Forest on the reference sweep (tests/data/rf) (paper settings)
  const auto data = drilos::ml::read_csv(std::string(DRILOS_TEST_DATA_DIR) + "/rf/dem_n250_train.csv",
                                         {"x1", "x2"}, {"y_a", "y_b", "y_c"});
  auto t = Clock::now();
  auto forest = std::make_shared<const drilos::ml::Forest>(
      drilos::ml::Forest::fit(data.X, data.Y, drilos::ml::ForestSettings{}, data.input_names, data.output_names));
  std::printf("forest fit (200 trees per output, n = 200): %.3f s\n", since(t));
  const auto problem = make_problem(forest_surrogate(forest, "dem_n250"), {{"x1", 6e6, 9e6}, {"x2", 400, 1000}}, {});
  // Single-point prediction through the surrogate (the optimiser's use)
  {
    drilos::Rng rng(2);
    const int n = 20000;
    std::vector<double> x(2);
    double sink = 0;
    t = Clock::now();
    for (int i = 0; i < n; ++i) {
      x[0] = rng.uniform(6e6, 9e6);
      x[1] = rng.uniform(400, 1000);
      sink += problem.predict(x)[0];
    }
    const double s = since(t);
    std::printf("surrogate single-point prediction: %.0f calls/s (scikit-learn reference ~180/s: x%.0f) [%.3g]\n",
                n / s, n / s / 180.0, sink / n);
  }
  // Full calibration (mean, +se, -se) of paper Table 2, matrix
  {
    const auto rows = read_empirical_csv(std::string(DRILOS_SOURCE_DIR) + "/data/empirical_table2.csv");
    const auto& emp = find_row(rows, "empirical", "matrix", "table2");
    std::vector<double> wall, cpu;
    CalibrationResult last;
    for (int r = 0; r < 5; ++r) {
      t = Clock::now();
      const std::clock_t c = std::clock();
      last = calibrate(problem, emp, InversionSettings{});
      wall.push_back(since(t));
      cpu.push_back(cpu_since(c));
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    int evals = 0;
    for (const auto& run : last.runs) evals += run.n_evals;
    std::printf("three-run calibration (Table 2 matrix): median %.3f s wall, %.3f s CPU, %d evaluations; "
                "target < 1 s: %.1fx under\n",
                wall[2], cpu[2], evals, 1.0 / cpu[2]);
    std::printf("  OF mean/+se/-se: %.3g / %.3g / %.3g %%; x1 = %.4g (cv %.1f %%), x2 = %.4g (cv %.1f %%)\n",
                100 * last.runs[0].objective, 100 * last.runs[1].objective, 100 * last.runs[2].objective,
                last.parameters[0].values[0], 100 * last.parameters[0].cv, last.parameters[1].values[0],
                100 * last.parameters[1].cv);
  }
  return 0;
}
