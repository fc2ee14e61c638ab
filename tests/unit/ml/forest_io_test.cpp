// Forest files: save -> load gives bit-identical predictions, names and scores.
#include <gtest/gtest.h>

#include <filesystem>

#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/ml/forest.hpp"
#include "ml_fixtures.hpp"

namespace drilos::ml {
namespace {

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("drilos_ml_" + std::to_string(::getpid()) + "_" + name);
}

TEST(ForestIo, SaveThenLoadGivesBitIdenticalPredictions) {
  const Dataset d = fixtures::one_relevant_input(250, 0.2, 8);
  Eigen::MatrixXd Y(d.n_samples(), 3);
  Y.col(0) = d.Y.col(0);
  Y.col(1) = 3e-6 * d.X.col(1).array().exp();
  Y.col(2) = d.X.col(0).array() * d.X.col(1).array();
  const Eigen::MatrixXd Xq = Eigen::MatrixXd::Random(500, 2).array().abs();
  for (MultiOutput mode : {MultiOutput::per_output, MultiOutput::joint}) {
    const Forest f = Forest::fit(d.X, Y, {.n_trees = 25, .max_depth = 12, .seed = 5, .mode = mode},
                                 {"stiffness", "bond"}, {"a", "b", "c"});
    const auto path = temp_file(std::string("forest_") + to_string(mode) + ".h5");
    f.save(path);
    const Forest g = Forest::load(path);
    std::filesystem::remove(path);
    EXPECT_EQ(g.input_names(), (std::vector<std::string>{"stiffness", "bond"}));
    EXPECT_EQ(g.output_names(), (std::vector<std::string>{"a", "b", "c"}));
    EXPECT_EQ(g.settings().mode, mode);
    EXPECT_EQ(g.settings().n_trees, 25);
    EXPECT_EQ(g.settings().max_depth, 12);
    EXPECT_EQ(g.settings().seed, 5u);
    EXPECT_EQ(g.n_training_samples(), 250);
    EXPECT_TRUE((f.predict(Xq).array() == g.predict(Xq).array()).all());
    EXPECT_TRUE((f.predict_sd(Xq).array() == g.predict_sd(Xq).array()).all());
    EXPECT_TRUE((f.mdi_importance().array() == g.mdi_importance().array()).all());
    EXPECT_TRUE((f.oob_r2().array() == g.oob_r2().array()).all());
    double y1[3], y2[3];
    const double x[2] = {0.3, 0.7};
    f.predict(x, y1);
    g.predict(x, y2);
    for (int o = 0; o < 3; ++o) EXPECT_EQ(y1[o], y2[o]);
  }
}

TEST(ForestIo, FileThatIsNotAForestIsRejected) {
  const auto path = temp_file("not_a_forest.h5");
  {
    auto f = h5::File::create(path);
    f.write("inputs", std::vector<double>{1.0, 2.0});
  }
  try {
    Forest::load(path);
    ADD_FAILURE() << "no error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("format"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(Forest::load(temp_file("missing.h5")), drilos::Error);
}

}  // namespace
}  // namespace drilos::ml
