#pragma once
// Scores and resampling for the forest: R² per output, seeded train/test split and
// k-fold cross-validation, permutation importance on held-out data.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "drilos/ml/forest.hpp"

namespace drilos::ml {

// Coefficient of determination per output: R² = 1 - Σ(y - ŷ)² / Σ(y - ȳ)² (q values).
// An output with zero variance gets 1 when predicted exactly, else 0 (scikit-learn).
Eigen::VectorXd r2_score(const Eigen::MatrixXd& Y_true, const Eigen::MatrixXd& Y_pred);

// Random split of 0..n-1: ceil(test_fraction * n) test rows, the rest train (both sorted
// by a seeded shuffle, not by index). test_fraction in (0, 1).
struct TrainTestSplit {
  std::vector<int> train;
  std::vector<int> test;
};
TrainTestSplit train_test_split(int n, double test_fraction = 0.2, std::uint64_t seed = 2);

// k folds of a seeded permutation of 0..n-1 (fold sizes differ by at most one); fold i
// tests on its rows and trains on the others.
std::vector<TrainTestSplit> kfold(int n, int k, std::uint64_t seed = 2);

// k-fold cross-validation: fits one forest per fold, returns the test R² (k x q).
Eigen::MatrixXd cross_validate(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y,
                               const ForestSettings& settings, int k, std::uint64_t seed = 2);

// Permutation importance (Breiman 2001): drop in R² per output when one input column of
// the held-out set is shuffled, averaged over n_repeats seeded shuffles (p x q mean and
// standard deviation). Not normalised.
struct PermutationImportance {
  Eigen::MatrixXd mean;  // p x q
  Eigen::MatrixXd sd;    // p x q
};
PermutationImportance permutation_importance(const Forest& forest, const Eigen::MatrixXd& X,
                                             const Eigen::MatrixXd& Y, int n_repeats = 5,
                                             std::uint64_t seed = 2);

}  // namespace drilos::ml
