// Test helper (not a product executable): trains the paper-settings forest on the shared
// reference sweep and saves it, for the drilos-calibrate end-to-end checks.
//   calib_reference_forest TRAIN.csv OUT.h5
#include <cstdio>

#include "drilos/ml/dataset.hpp"
#include "drilos/ml/forest.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: calib_reference_forest TRAIN.csv OUT.h5\n");
    return 2;
  }
  try {
    const auto d = drilos::ml::read_csv(argv[1], {"x1", "x2"}, {"y_a", "y_b", "y_c"});
    const auto f = drilos::ml::Forest::fit(d.X, d.Y, drilos::ml::ForestSettings{}, d.input_names, d.output_names);
    f.save(argv[2]);
    std::printf("wrote %s\n", argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
