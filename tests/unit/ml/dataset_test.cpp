// Training data: CSV with named columns, HDF5 sweep files, and their errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "drilos/base/error.hpp"
#include "drilos/ml/dataset.hpp"
#include "ml_fixtures.hpp"

namespace drilos::ml {
namespace {

std::filesystem::path write_text(const std::string& name, const std::string& text) {
  const auto path =
      std::filesystem::temp_directory_path() / ("drilos_ml_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path;
}

void expect_error(const std::function<void()>& fn, const std::vector<std::string>& needles) {
  try {
    fn();
    ADD_FAILURE() << "no error";
  } catch (const drilos::Error& e) {
    for (const auto& nd : needles) EXPECT_NE(std::string(e.what()).find(nd), std::string::npos) << e.what();
  }
}

TEST(Dataset, CsvColumnsArePickedByNameInTheRequestedOrder) {
  const auto path = write_text("ok.csv", "row, b ,a,c\n0,1.5,2,3e-6\n# comment\n\n1,-4,5.25,6\n");
  const Dataset d = read_csv(path, {"a", "b"}, {"c"});
  ASSERT_EQ(d.n_samples(), 2);
  EXPECT_EQ(d.X(0, 0), 2.0);
  EXPECT_EQ(d.X(0, 1), 1.5);
  EXPECT_EQ(d.X(1, 0), 5.25);
  EXPECT_EQ(d.X(1, 1), -4.0);
  EXPECT_EQ(d.Y(0, 0), 3e-6);
  EXPECT_EQ(d.Y(1, 0), 6.0);
  EXPECT_EQ(d.input_names, (std::vector<std::string>{"a", "b"}));
  std::filesystem::remove(path);
}

TEST(Dataset, ReferenceCsvReadsAllRows) {
  const Dataset d = read_csv(fixtures::reference_rf("dem_n250_train.csv"), {"x1", "x2"}, {"y_a", "y_b", "y_c"});
  EXPECT_EQ(d.n_samples(), 200);
  EXPECT_GE(d.X.col(0).minCoeff(), 6e6);
  EXPECT_LE(d.X.col(0).maxCoeff(), 9e6);
  EXPECT_GE(d.X.col(1).minCoeff(), 400.0);
  EXPECT_LE(d.X.col(1).maxCoeff(), 1000.0);
}

TEST(Dataset, BadCsvValuesShapesAndNamesAreRejectedNamingFileLineAndColumn) {
  const auto nan = write_text("nan.csv", "x,y\n1,2\n2,nan\n");
  expect_error([&] { read_csv(nan, {"x"}, {"y"}); }, {nan.string(), "line 3", "column 'y'", "'nan'", "finite"});
  const auto inf = write_text("inf.csv", "x,y\n1,2\ninf,3\n");
  expect_error([&] { read_csv(inf, {"x"}, {"y"}); }, {"line 3", "column 'x'", "'inf'"});
  const auto text = write_text("text.csv", "x,y\n1,2\n2,abc\n");
  expect_error([&] { read_csv(text, {"x"}, {"y"}); }, {"line 3", "'abc'"});
  const auto empty_field = write_text("emptyfield.csv", "x,y\n1,\n");
  expect_error([&] { read_csv(empty_field, {"x"}, {"y"}); }, {"line 2", "column 'y'"});
  const auto short_row = write_text("short.csv", "x,y,z\n1,2,3\n4,5\n");
  expect_error([&] { read_csv(short_row, {"x"}, {"y"}); }, {"line 3", "2 fields", "expected 3"});
  const auto ok = write_text("ok2.csv", "x,y\n1,2\n");
  expect_error([&] { read_csv(ok, {"x", "w"}, {"y"}); }, {ok.string(), "column 'w'", "no such column", "x, y"});
  expect_error([&] { read_csv(ok, {"x"}, {"x"}); }, {"both input and output"});
  const auto header_only = write_text("header.csv", "x,y\n");
  expect_error([&] { read_csv(header_only, {"x"}, {"y"}); }, {"no data rows"});
  expect_error([&] { read_csv("/nonexistent/file.csv", {"x"}, {"y"}); }, {"/nonexistent/file.csv"});
  for (const auto& p : {nan, inf, text, empty_field, short_row, ok, header_only}) std::filesystem::remove(p);
}

TEST(Dataset, SweepFileRoundTripsAndSelectsColumns) {
  Dataset d;
  d.X.resize(3, 2);
  d.X << 1, 2, 3, 4, 5, 6;
  d.Y.resize(3, 2);
  d.Y << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  d.input_names = {"k", "s"};
  d.output_names = {"a", "b"};
  const auto path = std::filesystem::temp_directory_path() / ("drilos_ml_sweep_" + std::to_string(::getpid()) + ".h5");
  write_sweep(path, d);
  const Dataset all = read_sweep(path);
  EXPECT_TRUE((all.X.array() == d.X.array()).all());
  EXPECT_TRUE((all.Y.array() == d.Y.array()).all());
  EXPECT_EQ(all.output_names, d.output_names);
  const Dataset some = read_dataset(path, {"s"}, {"b", "a"});
  EXPECT_EQ(some.X(2, 0), 6.0);
  EXPECT_EQ(some.Y(1, 0), 0.4);
  EXPECT_EQ(some.Y(1, 1), 0.3);
  expect_error([&] { read_sweep(path, {"q"}, {}); }, {path.string(), "column 'q'"});
  d.Y(1, 1) = std::numeric_limits<double>::quiet_NaN();
  write_sweep(path, d);
  expect_error([&] { read_sweep(path); }, {"outputs", "row 1", "column 'b'"});
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace drilos::ml
