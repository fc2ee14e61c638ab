#pragma once
// Data sets shared by the ml tests and benchmarks.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>

#include "drilos/base/random.hpp"
#include "drilos/ml/dataset.hpp"

namespace drilos::ml::fixtures {

// y = exp(2 x1) + noise_sd * N(0, 1), x1, x2 ~ U(0, 1); x2 is irrelevant.
inline Dataset one_relevant_input(int n, double noise_sd, std::uint64_t seed) {
  Rng rng(seed);
  Dataset d;
  d.X.resize(n, 2);
  d.Y.resize(n, 1);
  for (int i = 0; i < n; ++i) {
    d.X(i, 0) = rng.uniform();
    d.X(i, 1) = rng.uniform();
    d.Y(i, 0) = std::exp(2.0 * d.X(i, 0)) + noise_sd * rng.normal();
  }
  d.input_names = {"x1", "x2"};
  d.output_names = {"y"};
  return d;
}

// One of the reference CSVs in tests/data/rf (see its README.md for provenance and the
// scikit-learn figures).
inline std::string reference_rf(const std::string& file) {
  return std::string(DRILOS_TEST_DATA_DIR) + "/rf/" + file;
}

}  // namespace drilos::ml::fixtures
