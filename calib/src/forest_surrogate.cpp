// Adapter from drilos::ml::Forest to the inversion's Surrogate.
#include "drilos/calib/forest_surrogate.hpp"

namespace drilos::calib {

Surrogate forest_surrogate(std::shared_ptr<const ml::Forest> forest, const std::string& source) {
  Surrogate s;
  s.input_names = forest->input_names();
  s.output_names = forest->output_names();
  s.source = source;
  s.predict = [f = std::move(forest)](const double* x, double* y) { f->predict(x, y); };
  return s;
}

Surrogate load_forest_surrogate(const std::filesystem::path& path) {
  return forest_surrogate(std::make_shared<const ml::Forest>(ml::Forest::load(path)), path.string());
}

}  // namespace drilos::calib
