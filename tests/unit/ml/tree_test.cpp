// CART trees: hand-worked splits, exact reproduction when fully grown, stopping rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>

#include "drilos/base/random.hpp"
#include "drilos/ml/forest.hpp"

namespace drilos::ml {
namespace {

ForestSettings single_tree(int max_depth, MultiOutput mode = MultiOutput::per_output) {
  return ForestSettings{.n_trees = 1, .max_depth = max_depth, .bootstrap = false, .mode = mode,
                        .oob_score = false};
}

// Depth of each tree, walked from the flat arrays.
int tree_depth(const Forest& f, int t) {
  const Node* root = f.nodes().data() + f.tree_begin()[t];
  std::function<int(int)> depth = [&](int i) -> int {
    if (root[i].feature < 0) return 0;
    return 1 + std::max(depth(root[i].child), depth(root[i].child + 1));
  };
  return depth(0);
}

// Hand-worked: x1 = 1..6, y = 1 1 1 5 5 6. Candidate splits on x1 (left/right SSE):
//   1.5: 0 + 23.2   2.5: 0 + 14.75   3.5: 0 + 2/3   4.5: 12 + 0.5   5.5: 19.2 + 0
// x2 = 3 1 4 1 5 9 orders y as 1 5 | 1 1 5 6, whose best split (4.5: 1 5 1 1 | 5 6, SSE 12
// + 0.5) is worse. Best: x1 <= 3.5, left mean 1, right mean 16/3.
TEST(CartTree, DepthOneSplitAndLeafValuesMatchHandWorkedCase) {
  Eigen::MatrixXd X(6, 2);
  X << 1, 3, 2, 1, 3, 4, 4, 1, 5, 5, 6, 9;
  Eigen::MatrixXd Y(6, 1);
  Y << 1, 1, 1, 5, 5, 6;
  const Forest f = Forest::fit(X, Y, single_tree(1));
  ASSERT_EQ(f.n_nodes(), 3u);
  const Node& root = f.nodes()[0];
  EXPECT_EQ(root.feature, 0);
  EXPECT_DOUBLE_EQ(root.value, 3.5);  // midpoint of 3 and 4
  EXPECT_DOUBLE_EQ(f.nodes()[root.child].value, 1.0);
  EXPECT_DOUBLE_EQ(f.nodes()[root.child + 1].value, 16.0 / 3.0);
  // Prediction on either side of the threshold, and at it (goes left)
  double x[2] = {3.5, 0.0}, y = 0.0;
  f.predict(x, &y);
  EXPECT_DOUBLE_EQ(y, 1.0);
  x[0] = 3.6;
  f.predict(x, &y);
  EXPECT_DOUBLE_EQ(y, 16.0 / 3.0);
  // MDI: only x1 splits
  EXPECT_DOUBLE_EQ(f.mdi_importance()(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(f.mdi_importance()(1, 0), 0.0);
}

// A repeated sample counts twice, as a bootstrap weight of 2 does. Same data, with
// the last sample (y = 6) given twice: right leaf mean (5 + 5 + 6 + 6) / 4 = 5.5.
TEST(CartTree, RepeatedSampleCountsTwiceInLeafMean) {
  Eigen::MatrixXd X(7, 1);
  X << 1, 2, 3, 4, 5, 6, 6;
  Eigen::MatrixXd Y(7, 1);
  Y << 1, 1, 1, 5, 5, 6, 6;
  const Forest f = Forest::fit(X, Y, single_tree(1));
  EXPECT_DOUBLE_EQ(f.nodes()[0].value, 3.5);
  EXPECT_DOUBLE_EQ(f.nodes()[f.nodes()[0].child + 1].value, 5.5);
}

// Joint mode: the root split minimises the summed SSE of the standardised outputs. Checked
// against a brute-force search written from the definition, with output 2 scaled by 1e6
// (raw SSE would follow output 2 alone).
TEST(CartTree, JointRootSplitMinimisesStandardisedSummedSquaredError) {
  const int n = 40;
  Rng rng(7);
  Eigen::MatrixXd X(n, 2), Y(n, 2);
  for (int i = 0; i < n; ++i) {
    X(i, 0) = rng.uniform();
    X(i, 1) = rng.uniform();
    Y(i, 0) = (X(i, 0) > 0.3 ? 1.0 : 0.0) + 0.1 * rng.normal();          // steps in x1
    Y(i, 1) = 1e6 * ((X(i, 1) > 0.6 ? 0.3 : 0.0) + 0.1 * rng.normal());  // weaker step in x2
  }
  // Brute force over all (feature, threshold between distinct sorted values)
  Eigen::MatrixXd Z = Y;
  for (int o = 0; o < 2; ++o) {
    const double mu = Y.col(o).mean();
    const double sd = std::sqrt((Y.col(o).array() - mu).square().mean());
    Z.col(o) = (Y.col(o).array() - mu) / sd;
  }
  const auto sse = [&](const std::vector<int>& ids, int o, const Eigen::MatrixXd& M) {
    double m = 0.0;
    for (int i : ids) m += M(i, o);
    m /= static_cast<double>(ids.size());
    double s = 0.0;
    for (int i : ids) s += (M(i, o) - m) * (M(i, o) - m);
    return s;
  };
  const auto best_split = [&](const Eigen::MatrixXd& M) {
    double best = std::numeric_limits<double>::infinity();
    int best_f = -1;
    double best_thr = 0.0;
    for (int f = 0; f < 2; ++f)
      for (int a = 0; a < n; ++a) {
        const double thr = X(a, f);  // split "x <= X(a, f)"
        std::vector<int> L, R;
        for (int i = 0; i < n; ++i) (X(i, f) <= thr ? L : R).push_back(i);
        if (L.empty() || R.empty()) continue;
        const double total = sse(L, 0, M) + sse(R, 0, M) + sse(L, 1, M) + sse(R, 1, M);
        if (total < best) {
          best = total;
          best_f = f;
          best_thr = thr;
        }
      }
    return std::pair{best_f, best_thr};
  };
  const auto [f_std, thr_std] = best_split(Z);
  const auto [f_raw, thr_raw] = best_split(Y);
  ASSERT_NE(f_std, f_raw) << "the test needs the scaling to matter";
  const Forest forest = Forest::fit(X, Y, single_tree(1, MultiOutput::joint));
  const Node& root = forest.nodes()[0];
  EXPECT_EQ(root.feature, f_std);
  // Threshold lies between the brute-force lower value and the next larger one
  double next = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i)
    if (X(i, f_std) > thr_std) next = std::min(next, X(i, f_std));
  EXPECT_GE(root.value, thr_std);
  EXPECT_LT(root.value, next);
  // Leaves hold the raw-unit means of both outputs
  Eigen::Vector2d left = Eigen::Vector2d::Zero(), right = Eigen::Vector2d::Zero();
  int nl = 0, nr = 0;
  for (int i = 0; i < n; ++i) {
    if (X(i, f_std) <= thr_std) { left += Y.row(i).transpose(); ++nl; }
    else { right += Y.row(i).transpose(); ++nr; }
  }
  const double* lv = forest.leaf_values().data() + forest.nodes()[root.child].child;
  const double* rv = forest.leaf_values().data() + forest.nodes()[root.child + 1].child;
  EXPECT_NEAR(lv[0], left(0) / nl, 1e-12);
  EXPECT_NEAR(lv[1], left(1) / nl, 1e-12 * 1e6);
  EXPECT_NEAR(rv[0], right(0) / nr, 1e-12);
  EXPECT_NEAR(rv[1], right(1) / nr, 1e-12 * 1e6);
}

TEST(CartTree, FullyGrownTreeWithoutBootstrapReproducesTrainingTargets) {
  const int n = 300;
  Rng rng(11);
  Eigen::MatrixXd X(n, 3), Y(n, 2);
  for (int i = 0; i < n; ++i) {
    for (int f = 0; f < 3; ++f) X(i, f) = rng.uniform();
    Y(i, 0) = rng.normal();
    Y(i, 1) = 1e-6 * rng.uniform();
  }
  for (MultiOutput mode : {MultiOutput::per_output, MultiOutput::joint}) {
    const Forest f = Forest::fit(X, Y, single_tree(50, mode));
    const Eigen::MatrixXd P = f.predict(X);
    for (int i = 0; i < n; ++i)
      for (int o = 0; o < 2; ++o) ASSERT_EQ(P(i, o), Y(i, o)) << to_string(mode) << " row " << i;
  }
}

TEST(CartTree, DepthLimitAndMinimumLeafSizeAreRespected) {
  const int n = 200;
  Rng rng(5);
  Eigen::MatrixXd X(n, 2), Y(n, 1);
  for (int i = 0; i < n; ++i) {
    X(i, 0) = rng.uniform();
    X(i, 1) = rng.uniform();
    Y(i, 0) = rng.normal();
  }
  ForestSettings s = single_tree(3);
  const Forest shallow = Forest::fit(X, Y, s);
  EXPECT_EQ(tree_depth(shallow, 0), 3);
  EXPECT_LE(shallow.n_nodes(), 15u);
  // min_samples_leaf = 7: every leaf of a fully grown tree has >= 7 training samples
  s.max_depth = 50;
  s.min_samples_leaf = 7;
  const Forest f = Forest::fit(X, Y, s);
  std::vector<int> per_leaf(f.n_nodes(), 0);
  for (int i = 0; i < n; ++i) {
    const Node* root = f.nodes().data();
    int j = 0;
    while (root[j].feature >= 0) j = root[j].child + (X(i, root[j].feature) > root[j].value ? 1 : 0);
    ++per_leaf[j];
  }
  int leaves = 0;
  for (std::size_t j = 0; j < f.n_nodes(); ++j)
    if (f.nodes()[j].feature < 0) {
      ++leaves;
      EXPECT_GE(per_leaf[j], 7) << "leaf " << j;
    }
  EXPECT_GT(leaves, 5);
}

}  // namespace
}  // namespace drilos::ml
