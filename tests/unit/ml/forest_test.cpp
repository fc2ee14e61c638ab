// Forests: importances, determinism across thread counts, spread, accuracy on the reference
// reference data, rejection of bad settings and data.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "drilos/ml/dataset.hpp"
#include "drilos/ml/forest.hpp"
#include "drilos/ml/metrics.hpp"
#include "ml_fixtures.hpp"

namespace drilos::ml {
namespace {

TEST(Forest, RelevantInputCarriesImportanceAndIrrelevantOneDoesNot) {
  const Dataset d = fixtures::one_relevant_input(600, 0.05, 3);
  const auto split = train_test_split(d.n_samples(), 0.2, 2);
  const Dataset train = subset(d, split.train), test = subset(d, split.test);
  const ForestSettings s{.n_trees = 100, .seed = 2};
  const Forest f = Forest::fit(train.X, train.Y, s, train.input_names, train.output_names);
  // MDI share of x1
  EXPECT_GT(f.mdi_importance()(0, 0), 0.9);
  EXPECT_NEAR(f.mdi_importance().col(0).sum(), 1.0, 1e-12);
  // Permutation share of x1 on the held-out part
  const auto pi = permutation_importance(f, test.X, test.Y, 5, 2);
  const double share = pi.mean(0, 0) / (std::max(0.0, pi.mean(0, 0)) + std::max(0.0, pi.mean(1, 0)));
  EXPECT_GT(share, 0.9);
  EXPECT_GT(pi.mean(0, 0), 0.5);  // shuffling x1 destroys the fit
  // Accuracy on the held-out part and out of bag
  const Eigen::VectorXd r2 = r2_score(test.Y, f.predict(test.X));
  EXPECT_GT(r2(0), 0.95);
  EXPECT_GT(f.oob_r2()(0), 0.95);
  EXPECT_NEAR(f.oob_r2()(0), r2(0), 0.03);
}

TEST(Forest, SameSeedGivesIdenticalForestOnOneAndTwoThreads) {
  const Dataset d = fixtures::one_relevant_input(300, 0.1, 4);
  Eigen::MatrixXd Y(d.n_samples(), 2);
  Y.col(0) = d.Y.col(0);
  Y.col(1) = d.X.col(1).array().square();
  for (MultiOutput mode : {MultiOutput::per_output, MultiOutput::joint}) {
    ForestSettings s{.n_trees = 40, .seed = 9, .mode = mode, .n_threads = 1};
    const Forest one = Forest::fit(d.X, Y, s);
    s.n_threads = 2;
    const Forest two = Forest::fit(d.X, Y, s);
    ASSERT_EQ(one.n_nodes(), two.n_nodes());
    EXPECT_EQ(0, std::memcmp(one.nodes().data(), two.nodes().data(), one.n_nodes() * sizeof(Node)));
    EXPECT_EQ(one.leaf_values(), two.leaf_values());
    EXPECT_TRUE((one.predict(d.X).array() == two.predict(d.X).array()).all());
    EXPECT_TRUE((one.mdi_importance().array() == two.mdi_importance().array()).all());
    EXPECT_TRUE((one.oob_r2().array() == two.oob_r2().array()).all());
    // A different seed changes the forest (the comparison above can fail)
    s.seed = 10;
    const Forest other = Forest::fit(d.X, Y, s);
    EXPECT_FALSE(other.n_nodes() == one.n_nodes() &&
                 std::memcmp(one.nodes().data(), other.nodes().data(), one.n_nodes() * sizeof(Node)) == 0);
  }
}

// Per-tree predictions by an independent walk of the flat arrays.
std::vector<double> per_tree(const Forest& f, const double* x, int output) {
  std::vector<double> v;
  const bool joint = f.settings().mode == MultiOutput::joint;
  const int n_trees = static_cast<int>(f.tree_begin().size()) - 1;
  for (int t = 0; t < n_trees; ++t) {
    if (!joint && t / f.settings().n_trees != output) continue;
    const Node* root = f.nodes().data() + f.tree_begin()[t];
    int j = 0;
    while (root[j].feature >= 0) j = x[root[j].feature] <= root[j].value ? root[j].child : root[j].child + 1;
    v.push_back(joint ? f.leaf_values()[root[j].child + output] : root[j].value);
  }
  return v;
}

TEST(Forest, PredictionIsTreeMeanAndSpreadIsTreeStandardDeviation) {
  const Dataset d = fixtures::one_relevant_input(200, 0.3, 5);
  Eigen::MatrixXd Y(d.n_samples(), 2);
  Y.col(0) = d.Y.col(0);
  Y.col(1) = 1e-5 * d.X.col(1);
  for (MultiOutput mode : {MultiOutput::per_output, MultiOutput::joint}) {
    const Forest f = Forest::fit(d.X, Y, {.n_trees = 30, .mode = mode});
    for (int i = 0; i < 20; ++i) {
      const double x[2] = {0.05 * i, 1.0 - 0.04 * i};
      double y[2], mean[2], sd[2];
      f.predict(x, y);
      f.predict_spread(x, mean, sd);
      for (int o = 0; o < 2; ++o) {
        const auto v = per_tree(f, x, o);
        ASSERT_EQ(v.size(), 30u);
        double m = 0.0, s2 = 0.0;
        for (double vi : v) m += vi;
        m /= 30.0;
        for (double vi : v) s2 += (vi - m) * (vi - m);
        EXPECT_NEAR(y[o], m, 1e-13 * std::abs(m));
        EXPECT_EQ(mean[o], y[o]);
        EXPECT_NEAR(sd[o], std::sqrt(s2 / 30.0), 1e-9 * std::sqrt(s2 / 30.0) + 1e-300);
      }
    }
    const Eigen::MatrixXd S = f.predict_sd(d.X.topRows(5));
    EXPECT_EQ(S.rows(), 5);
    EXPECT_TRUE((S.array() >= 0.0).all());
  }
}

// The prediction table gives the tree descent's mean bit for bit (exact sums) and its
// spread to rounding, at random points, exactly on split thresholds (cell boundaries) and
// outside the training box.
TEST(Forest, PredictionTableMatchesTreeDescentBitForBit) {
  const Dataset d = fixtures::one_relevant_input(150, 0.3, 12);
  Eigen::MatrixXd Y(d.n_samples(), 2);
  Y.col(0) = d.Y.col(0);
  Y.col(1) = 1e-5 * (d.X.col(1).array() + d.X.col(0).array().square());
  for (MultiOutput mode : {MultiOutput::per_output, MultiOutput::joint}) {
    Forest f = Forest::fit(d.X, Y, {.n_trees = 50, .mode = mode});
    ASSERT_TRUE(f.has_table()) << to_string(mode);
    ASSERT_TRUE(f.has_spread_table()) << to_string(mode);
    std::vector<std::array<double, 2>> pts;
    Rng rng(3);
    for (int i = 0; i < 2000; ++i) pts.push_back({rng.uniform(-0.1, 1.1), rng.uniform(-0.1, 1.1)});
    for (std::size_t j = 0; j < f.nodes().size(); j += 5)  // on thresholds
      if (f.nodes()[j].feature >= 0) {
        std::array<double, 2> x{rng.uniform(), rng.uniform()};
        x[f.nodes()[j].feature] = f.nodes()[j].value;
        pts.push_back(x);
      }
    for (const auto& x : pts) {
      double a[2], b[2], ma[2], sa[2], mb[2], sb[2];
      f.predict(x.data(), a);
      f.predict_trees(x.data(), b);
      f.predict_spread(x.data(), ma, sa);
      f.predict_spread_trees(x.data(), mb, sb);
      for (int o = 0; o < 2; ++o) {
        ASSERT_EQ(a[o], b[o]) << to_string(mode) << " x = " << x[0] << ", " << x[1];
        ASSERT_EQ(ma[o], a[o]);
        ASSERT_EQ(mb[o], b[o]);
        ASSERT_NEAR(sa[o], sb[o], 1e-6 * std::abs(b[o])) << to_string(mode);
      }
    }
    // Without a table the numbers come from the trees
    const Eigen::MatrixXd with_table = f.predict(d.X);
    f.set_table_max_bytes(0);
    EXPECT_FALSE(f.has_table());
    EXPECT_TRUE((with_table.array() == f.predict(d.X).array()).all());
  }
}

// Reference: scikit-learn 1.2.1 on the same splits (tests/data/rf/README.md).
struct Reference {
  const char* n;
  MultiOutput mode;
  double r2[3];
};

class ReferenceData : public ::testing::TestWithParam<Reference> {};

TEST_P(ReferenceData, TestR2WithinHundredthOfScikitLearnOrBetter) {
  const Reference ref = GetParam();
  const std::vector<std::string> in{"x1", "x2"}, out{"y_a", "y_b", "y_c"};
  const Dataset train = read_csv(fixtures::reference_rf(std::string("dem_n") + ref.n + "_train.csv"), in, out);
  const Dataset test = read_csv(fixtures::reference_rf(std::string("dem_n") + ref.n + "_test.csv"), in, out);
  const Forest f = Forest::fit(train.X, train.Y, {.n_trees = 200, .max_depth = 50, .seed = 2, .mode = ref.mode},
                               in, out);
  const Eigen::VectorXd r2 = r2_score(test.Y, f.predict(test.X));
  for (int o = 0; o < 3; ++o) {
    EXPECT_GT(r2(o), ref.r2[o] - 0.01) << out[o];
    std::printf("n=%s %s %s: R2 %.4f (scikit-learn %.3f), OOB %.4f\n", ref.n, to_string(ref.mode),
                out[o].c_str(), r2(o), ref.r2[o], f.oob_r2()(o));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Reference, ReferenceData,
    ::testing::Values(Reference{"250", MultiOutput::joint, {0.987, 0.983, 0.921}},
                      Reference{"250", MultiOutput::per_output, {0.989, 0.984, 0.922}},
                      Reference{"2500", MultiOutput::joint, {0.991, 0.990, 0.932}},
                      Reference{"2500", MultiOutput::per_output, {0.992, 0.989, 0.932}}),
    [](const auto& param_info) {
      return std::string("n") + param_info.param.n + "_" + to_string(param_info.param.mode);
    });

// Paper-style importances on the n = 250 data: bond strength x2 dominates every output
// (scikit-learn: 0.997, 0.996, 0.972 for a, b, c).
TEST(Forest, BondStrengthDominatesImportanceOnReferenceData) {
  const std::vector<std::string> in{"x1", "x2"}, out{"y_a", "y_b", "y_c"};
  const Dataset train = read_csv(fixtures::reference_rf("dem_n250_train.csv"), in, out);
  const Forest f = Forest::fit(train.X, train.Y, {}, in, out);
  const double sk[3] = {0.997, 0.996, 0.972};
  for (int o = 0; o < 3; ++o) EXPECT_NEAR(f.mdi_importance()(1, o), sk[o], 0.02) << out[o];
}

void expect_error(const std::function<void()>& fn, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "no error; expected one mentioning '" << needle << "'";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Forest, BadSettingsAndDataAreRejectedWithClearErrors) {
  Eigen::MatrixXd X = Eigen::MatrixXd::Random(20, 2), Y = Eigen::MatrixXd::Random(20, 1);
  expect_error([&] { Forest::fit(X, Y, {.max_depth = 0}); }, "max_depth");
  expect_error([&] { Forest::fit(X, Y, {.n_trees = 0}); }, "n_trees");
  expect_error([&] { Forest::fit(X, Y, {.min_samples_leaf = 0}); }, "min_samples_leaf");
  expect_error([&] { Forest::fit(X, Y, {.max_features = 3}); }, "max_features");
  expect_error([&] { Forest::fit(Eigen::MatrixXd(0, 2), Eigen::MatrixXd(0, 1)); }, "empty training set");
  expect_error([&] { Forest::fit(X, Eigen::MatrixXd::Random(19, 1)); }, "19 rows");
  expect_error([&] { Forest::fit(X, Y, {}, {"a"}); }, "input names");
  Eigen::MatrixXd Xn = X;
  Xn(4, 1) = std::numeric_limits<double>::quiet_NaN();
  expect_error([&] { Forest::fit(Xn, Y); }, "row 4 column 1");
  Eigen::MatrixXd Yi = Y;
  Yi(7, 0) = std::numeric_limits<double>::infinity();
  expect_error([&] { Forest::fit(X, Yi); }, "outputs row 7");
  const Forest f = Forest::fit(X, Y, {.n_trees = 3});
  expect_error([&] { f.predict(Eigen::MatrixXd::Random(3, 3)); }, "3 columns");
}

}  // namespace
}  // namespace drilos::ml
