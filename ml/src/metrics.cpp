// Scores and resampling: R², seeded splits, k-fold CV, permutation importance.
#include "drilos/ml/metrics.hpp"

#include <cmath>
#include <numeric>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"

namespace drilos::ml {
namespace {

// Fisher–Yates shuffle driven by drilos::Rng (portable across standard libraries).
void shuffle(std::vector<int>& v, Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.below(i));
    std::swap(v[i - 1], v[j]);
  }
}

std::vector<int> permutation(int n, std::uint64_t seed) {
  std::vector<int> v(static_cast<std::size_t>(n));
  std::iota(v.begin(), v.end(), 0);
  Rng rng(seed);
  shuffle(v, rng);
  return v;
}

}  // namespace

Eigen::VectorXd r2_score(const Eigen::MatrixXd& Y_true, const Eigen::MatrixXd& Y_pred) {
  if (Y_true.rows() != Y_pred.rows() || Y_true.cols() != Y_pred.cols())
    fail("r2_score", "predictions", std::to_string(Y_pred.rows()) + " x " + std::to_string(Y_pred.cols()),
         std::to_string(Y_true.rows()) + " x " + std::to_string(Y_true.cols()) + " (as the targets)");
  if (Y_true.rows() < 1) fail("r2_score", "", "0 samples", ">= 1");
  Eigen::VectorXd r2(Y_true.cols());
  for (Eigen::Index o = 0; o < Y_true.cols(); ++o) {
    // R² = 1 − SS_res / SS_tot
    const double mean = Y_true.col(o).mean();
    const double ss_res = (Y_true.col(o) - Y_pred.col(o)).squaredNorm();
    const double ss_tot = (Y_true.col(o).array() - mean).square().sum();
    r2(o) = ss_tot > 0.0 ? 1.0 - ss_res / ss_tot : (ss_res == 0.0 ? 1.0 : 0.0);
  }
  return r2;
}

TrainTestSplit train_test_split(int n, double test_fraction, std::uint64_t seed) {
  if (!(test_fraction > 0.0 && test_fraction < 1.0))
    fail("train_test_split", "test fraction", std::to_string(test_fraction), "in (0, 1)");
  const int n_test = static_cast<int>(std::ceil(test_fraction * n));
  if (n < 2 || n_test < 1 || n_test >= n)
    fail("train_test_split", "samples", std::to_string(n),
         "enough for a non-empty train and test part (test fraction " + std::to_string(test_fraction) + ")");
  const std::vector<int> perm = permutation(n, seed);
  TrainTestSplit s;
  s.test.assign(perm.begin(), perm.begin() + n_test);
  s.train.assign(perm.begin() + n_test, perm.end());
  return s;
}

std::vector<TrainTestSplit> kfold(int n, int k, std::uint64_t seed) {
  if (k < 2 || k > n) fail("kfold", "folds", std::to_string(k), "2 .. " + std::to_string(n) + " (samples)");
  const std::vector<int> perm = permutation(n, seed);
  std::vector<TrainTestSplit> folds(static_cast<std::size_t>(k));
  // Fold i holds positions [start_i, start_i + size_i) of the permutation
  int start = 0;
  for (int i = 0; i < k; ++i) {
    const int size = n / k + (i < n % k ? 1 : 0);
    for (int j = 0; j < n; ++j)
      (j >= start && j < start + size ? folds[i].test : folds[i].train).push_back(perm[j]);
    start += size;
  }
  return folds;
}

Eigen::MatrixXd cross_validate(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y,
                               const ForestSettings& settings, int k, std::uint64_t seed) {
  const auto folds = kfold(static_cast<int>(X.rows()), k, seed);
  Eigen::MatrixXd r2(k, Y.cols());
  for (int i = 0; i < k; ++i) {
    const auto& tr = folds[i].train;
    const auto& te = folds[i].test;
    const Forest f = Forest::fit(X(tr, Eigen::all), Y(tr, Eigen::all), settings);
    r2.row(i) = r2_score(Y(te, Eigen::all), f.predict(X(te, Eigen::all))).transpose();
  }
  return r2;
}

PermutationImportance permutation_importance(const Forest& forest, const Eigen::MatrixXd& X,
                                             const Eigen::MatrixXd& Y, int n_repeats, std::uint64_t seed) {
  if (n_repeats < 1) fail("permutation_importance", "repeats", std::to_string(n_repeats), ">= 1");
  if (X.rows() < 2) fail("permutation_importance", "held-out set", std::to_string(X.rows()) + " rows", ">= 2");
  const int p = static_cast<int>(X.cols()), q = static_cast<int>(Y.cols());
  const Eigen::VectorXd base = r2_score(Y, forest.predict(X));
  PermutationImportance out{Eigen::MatrixXd::Zero(p, q), Eigen::MatrixXd::Zero(p, q)};
  Eigen::MatrixXd Xp = X;
  for (int j = 0; j < p; ++j) {
    Eigen::MatrixXd drops(n_repeats, q);
    for (int r = 0; r < n_repeats; ++r) {
      // Shuffle column j with its own seeded stream; other columns untouched
      const std::vector<int> perm =
          permutation(static_cast<int>(X.rows()), derive_seed(seed, static_cast<std::uint64_t>(j) * n_repeats + r));
      for (Eigen::Index i = 0; i < X.rows(); ++i) Xp(i, j) = X(perm[i], j);
      drops.row(r) = (base - r2_score(Y, forest.predict(Xp))).transpose();
    }
    Xp.col(j) = X.col(j);
    out.mean.row(j) = drops.colwise().mean();
    for (int o = 0; o < q; ++o)
      out.sd(j, o) = std::sqrt((drops.col(o).array() - out.mean(j, o)).square().mean());
  }
  return out;
}

}  // namespace drilos::ml
