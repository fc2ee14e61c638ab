// Metrics and resampling: R² limits, split and fold bookkeeping, cross-validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "drilos/base/error.hpp"
#include "drilos/ml/metrics.hpp"
#include "ml_fixtures.hpp"

namespace drilos::ml {
namespace {

TEST(Metrics, R2IsOneForExactAndZeroForMeanPrediction) {
  Eigen::MatrixXd Y(4, 2);
  Y << 1, 10, 2, 20, 3, 40, 4, 80;
  EXPECT_DOUBLE_EQ(r2_score(Y, Y)(0), 1.0);
  Eigen::MatrixXd M = Y;
  M.col(0).setConstant(2.5);
  M.col(1).setConstant(37.5);
  const auto r2 = r2_score(Y, M);
  EXPECT_NEAR(r2(0), 0.0, 1e-15);
  EXPECT_NEAR(r2(1), 0.0, 1e-15);
  // Hand-worked: y = 1 2 3 4, ŷ = 1 2 3 5: SS_res = 1, SS_tot = 5 -> R² = 0.8
  M = Y;
  M(3, 0) = 5;
  EXPECT_NEAR(r2_score(Y, M)(0), 0.8, 1e-15);
}

TEST(Metrics, TrainTestSplitIsSeededDisjointAndCovering) {
  const auto s = train_test_split(250, 0.2, 2);
  EXPECT_EQ(s.test.size(), 50u);
  EXPECT_EQ(s.train.size(), 200u);
  std::set<int> all(s.train.begin(), s.train.end());
  all.insert(s.test.begin(), s.test.end());
  EXPECT_EQ(all.size(), 250u);
  EXPECT_EQ(*all.begin(), 0);
  EXPECT_EQ(*all.rbegin(), 249);
  EXPECT_EQ(train_test_split(250, 0.2, 2).test, s.test);
  EXPECT_NE(train_test_split(250, 0.2, 3).test, s.test);
  EXPECT_EQ(train_test_split(11, 0.2, 1).test.size(), 3u);  // ceil(2.2)
  EXPECT_THROW(train_test_split(10, 0.0, 1), drilos::Error);
  EXPECT_THROW(train_test_split(1, 0.5, 1), drilos::Error);
}

TEST(Metrics, KFoldTestsEverySampleExactlyOnce) {
  const auto folds = kfold(23, 5, 4);
  ASSERT_EQ(folds.size(), 5u);
  std::vector<int> seen(23, 0);
  for (const auto& f : folds) {
    EXPECT_TRUE(f.test.size() == 4u || f.test.size() == 5u);
    EXPECT_EQ(f.test.size() + f.train.size(), 23u);
    for (int i : f.test) ++seen[i];
  }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }));
  EXPECT_THROW(kfold(5, 1, 0), drilos::Error);
}

TEST(Metrics, CrossValidatedR2IsHighOnSmoothData) {
  const Dataset d = fixtures::one_relevant_input(200, 0.05, 6);
  const Eigen::MatrixXd r2 = cross_validate(d.X, d.Y, {.n_trees = 30}, 4, 1);
  ASSERT_EQ(r2.rows(), 4);
  EXPECT_GT(r2.minCoeff(), 0.95);
}

}  // namespace
}  // namespace drilos::ml
