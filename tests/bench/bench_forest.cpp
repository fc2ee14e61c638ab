// Random-forest benchmark against the scikit-learn figures of tests/data/rf/README.md:
// fit time on 1 and 2 threads (both multi-output modes), batched prediction rate,
// single-point latency and rate, test R², for n = 250, 2500 (reference CSVs) and n = 25 000
// generated from the same recipe (power laws fitted to the reference n = 2500 data, with the
// fitted multiplicative log-normal noise, seeded).
//
//   build/release/tests/bench/bench_forest [--quick] [--no-large]
#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "../unit/ml/ml_fixtures.hpp"
#include "drilos/base/random.hpp"
#include "drilos/ml/dataset.hpp"
#include "drilos/ml/forest.hpp"
#include "drilos/ml/metrics.hpp"

using namespace drilos;
using namespace drilos::ml;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// Process CPU time [s]: on a shared, oversubscribed machine closer to the cost than wall time
double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

const std::vector<std::string> kIn{"x1", "x2"}, kOut{"y_a", "y_b", "y_c"};

// scikit-learn 1.2.1, 1 thread, 2-core machine (tests/data/rf/README.md): fit [s], test R²
struct SkRef {
  double fit_joint, fit_per;
  double r2_joint[3], r2_per[3];
};
const SkRef* sk_ref(int n) {
  static const SkRef r250{0.20, 0.46, {0.987, 0.983, 0.921}, {0.989, 0.984, 0.922}};
  static const SkRef r2500{0.69, 2.17, {0.991, 0.990, 0.932}, {0.992, 0.989, 0.932}};
  if (n == 250) return &r250;
  if (n == 2500) return &r2500;
  return nullptr;
}
constexpr double kSkSinglePointRate = 180.0;  // calls/s, n = 250 forest
constexpr double kSkBatchRate = 5.6e5;        // points/s

// Power law log y = c0 + c1 log x1 + c2 log x2 per output, fitted by least squares, and the
// residual standard deviation of log y (the multiplicative noise).
struct PowerLaw {
  Eigen::Vector3d c[3];
  double noise[3];
};
PowerLaw fit_power_laws(const Dataset& d) {
  const int n = d.n_samples();
  Eigen::MatrixXd A(n, 3);
  A.col(0).setOnes();
  A.col(1) = d.X.col(0).array().log();
  A.col(2) = d.X.col(1).array().log();
  PowerLaw pl;
  for (int o = 0; o < 3; ++o) {
    const Eigen::VectorXd b = d.Y.col(o).array().log();
    pl.c[o] = A.colPivHouseholderQr().solve(b);
    pl.noise[o] = std::sqrt((A * pl.c[o] - b).squaredNorm() / (n - 3));
  }
  return pl;
}
Dataset generate(const PowerLaw& pl, int n, std::uint64_t seed) {
  Rng rng(seed);
  Dataset d;
  d.X.resize(n, 2);
  d.Y.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    d.X(i, 0) = rng.uniform(6e6, 9e6);      // particle stiffness [Pa]
    d.X(i, 1) = rng.uniform(400.0, 1000.0);  // bond strength [Pa]
    for (int o = 0; o < 3; ++o)
      d.Y(i, o) = std::exp(pl.c[o](0) + pl.c[o](1) * std::log(d.X(i, 0)) + pl.c[o](2) * std::log(d.X(i, 1)) +
                           pl.noise[o] * rng.normal());
  }
  d.input_names = kIn;
  d.output_names = kOut;
  return d;
}

Dataset concat(const Dataset& a, const Dataset& b) {
  Dataset d = a;
  d.X.conservativeResize(a.X.rows() + b.X.rows(), Eigen::NoChange);
  d.Y.conservativeResize(a.Y.rows() + b.Y.rows(), Eigen::NoChange);
  d.X.bottomRows(b.X.rows()) = b.X;
  d.Y.bottomRows(b.Y.rows()) = b.Y;
  return d;
}

void run_case(const std::string& label, int n, const Dataset& train, const Dataset& test, bool quick) {
  const SkRef* ref = sk_ref(n);
  std::printf("\n== %s: %d train / %d test samples ==\n", label.c_str(), train.n_samples(), test.n_samples());
  for (MultiOutput mode : {MultiOutput::joint, MultiOutput::per_output}) {
    const bool joint = mode == MultiOutput::joint;
    double fit_s[3] = {0, 0, 0}, fit_cpu1 = 1e300;
    Forest forest;
    for (int threads : {1, 2}) {
      // Fit: best of a few repeats (small cases), one run for the large case
      const int repeats = n <= 2500 && !quick ? 3 : 1;
      double best = 1e300;
      for (int r = 0; r < repeats; ++r) {
        const ForestSettings s{.n_trees = 200, .max_depth = 50, .seed = 2, .mode = mode, .n_threads = threads};
        const double t0 = now(), c0 = cpu_now();
        forest = Forest::fit(train.X, train.Y, s, kIn, kOut);
        best = std::min(best, now() - t0);
        if (threads == 1) fit_cpu1 = std::min(fit_cpu1, cpu_now() - c0);
      }
      fit_s[threads] = best;
    }
    const Eigen::VectorXd r2 = r2_score(test.Y, forest.predict(test.X));
    std::printf("[%s] %-10s fit 1 thread %.4f s, 2 threads %.4f s (speed-up %.2f), nodes %zu\n", label.c_str(),
                to_string(mode), fit_s[1], fit_s[2], fit_s[1] / fit_s[2], forest.n_nodes());
    std::printf("[%s] %-10s fit 1 thread CPU time %.4f s\n", label.c_str(), to_string(mode), fit_cpu1);
    if (ref) {
      const double sk = joint ? ref->fit_joint : ref->fit_per;
      std::printf("[%s] %-10s fit vs scikit-learn %.2f s (1 thread): %.1fx faster (wall), %.1fx (CPU time) "
                  "(target >= 3x) %s\n",
                  label.c_str(), to_string(mode), sk, sk / fit_s[1], sk / fit_cpu1,
                  sk / fit_s[1] >= 3.0 ? "PASS" : (sk / fit_cpu1 >= 3.0 ? "PASS on CPU time" : "MISS"));
    }
    std::printf("[%s] %-10s test R2 a/b/c %.4f / %.4f / %.4f", label.c_str(), to_string(mode), r2(0), r2(1), r2(2));
    if (ref) {
      const double* sk = joint ? ref->r2_joint : ref->r2_per;
      std::printf("  (scikit-learn %.3f / %.3f / %.3f, diff %+.4f / %+.4f / %+.4f)", sk[0], sk[1], sk[2], r2(0) - sk[0],
                  r2(1) - sk[1], r2(2) - sk[2]);
    }
    std::printf("  OOB %.4f / %.4f / %.4f\n", forest.oob_r2()(0), forest.oob_r2()(1), forest.oob_r2()(2));

    // Query points: uniform over the input box, fixed seed
    const int m = quick ? 20000 : 100000;
    Rng rng(77);
    Eigen::MatrixXd Xq(m, 2);
    for (int i = 0; i < m; ++i) {
      Xq(i, 0) = rng.uniform(6e6, 9e6);
      Xq(i, 1) = rng.uniform(400.0, 1000.0);
    }
    // Single point by tree descent first (no table yet), one call at a time on one thread
    {
      double x[2], y[3], checksum = 0.0;
      const int calls = quick ? 5000 : 20000;
      const double t0 = now(), c0 = cpu_now();
      for (int i = 0; i < calls; ++i) {
        x[0] = Xq(i % m, 0);
        x[1] = Xq(i % m, 1);
        forest.predict_trees(x, y);
        checksum += y[0];
      }
      const double dt = now() - t0, dc = cpu_now() - c0;
      std::printf("[%s] %-10s single point, tree descent: %.3f us/call wall (%.3g calls/s), %.3f us CPU (%.3g/s) [chk %.3g]\n",
                  label.c_str(), to_string(mode), 1e6 * dt / calls, calls / dt, 1e6 * dc / calls, calls / dc, checksum);
    }
    // Prediction table (built by the first single-point call; timed here)
    {
      const double t0 = now();
      const bool has = forest.has_table();
      std::printf("[%s] %-10s prediction table: %s (%.1f MB, built in %.3f s)\n", label.c_str(), to_string(mode),
                  has ? "yes" : "no (over the size limit)", forest.table_bytes() / 1e6, now() - t0);
    }
    // Batched prediction on 1 and 2 threads (threads from the forest's settings)
    for (int threads : {1, 2}) {
      const double t0 = now();
      Eigen::MatrixXd P(m, 3);
#pragma omp parallel for num_threads(threads) schedule(static)
      for (int i = 0; i < m; ++i) {
        double x[2] = {Xq(i, 0), Xq(i, 1)}, y[3];
        forest.predict(x, y);
        P(i, 0) = y[0];
        P(i, 1) = y[1];
        P(i, 2) = y[2];
      }
      const double rate = m / (now() - t0);
      std::printf("[%s] %-10s batched prediction, %d thread(s): %.3g points/s (scikit-learn %.2g: %.1fx)\n",
                  label.c_str(), to_string(mode), threads, rate, kSkBatchRate, rate / kSkBatchRate);
    }
    // Single point through predict() (table when present), one call at a time (the optimiser's use)
    {
      double x[2], y[3], checksum = 0.0;
      const int calls = quick ? 20000 : 100000;
      const double t0 = now(), c0 = cpu_now();
      for (int i = 0; i < calls; ++i) {
        x[0] = Xq(i % m, 0);
        x[1] = Xq(i % m, 1);
        forest.predict(x, y);
        checksum += y[0];
      }
      const double dt = now() - t0, dc = cpu_now() - c0;
      const double rate = calls / dt;
      std::printf("[%s] %-10s single point predict(): %.3f us/call wall, %.3g calls/s (target >= 2e5 %s; scikit-learn %.0f/s: %.0fx); CPU %.3f us (%.3g/s) [chk %.3g]\n",
                  label.c_str(), to_string(mode), 1e6 * dt / calls, rate, rate >= 2e5 ? "PASS" : "MISS",
                  kSkSinglePointRate, rate / kSkSinglePointRate, 1e6 * dc / calls, calls / dc, checksum);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IONBF, 0);
  bool quick = false, large = true;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--quick") == 0) quick = true;
    else if (std::strcmp(argv[a], "--no-large") == 0) large = false;
  }
  std::printf("bench_forest: %d OpenMP threads available%s\n", omp_get_max_threads(), quick ? " (quick)" : "");
  for (int n : {250, 2500}) {
    const std::string base = "dem_n" + std::to_string(n);
    const Dataset train = read_csv(fixtures::reference_rf(base + "_train.csv"), kIn, kOut);
    const Dataset test = read_csv(fixtures::reference_rf(base + "_test.csv"), kIn, kOut);
    run_case("n=" + std::to_string(n), n, train, test, quick);
  }
  if (!large) return 0;
  // n = 25 000 from the recipe fitted to all 2500 reference samples
  const Dataset all = concat(read_csv(fixtures::reference_rf("dem_n2500_train.csv"), kIn, kOut),
                             read_csv(fixtures::reference_rf("dem_n2500_test.csv"), kIn, kOut));
  const PowerLaw pl = fit_power_laws(all);
  std::printf("\nrecipe fitted to the n=2500 data: y = exp(c0) x1^c1 x2^c2 * exp(s N(0,1))\n");
  for (int o = 0; o < 3; ++o)
    std::printf("  %s: c0 %.4f  c1 %.4f  c2 %.4f  noise s %.4f\n", kOut[o].c_str(), pl.c[o](0), pl.c[o](1), pl.c[o](2),
                pl.noise[o]);
  const Dataset big = generate(pl, 25000, 2026);
  const auto split = train_test_split(big.n_samples(), 0.2, 2);
  run_case("n=25000", 25000, subset(big, split.train), subset(big, split.test), quick);
  return 0;
}
