// Uses one call of each installed drilos library, each checked against a hand-worked value,
// and reads the ci preset from the installed data folder (DRILOS_DATA_DIR).
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "drilos/base/random.hpp"
#include "drilos/calib/two_segment.hpp"
#include "drilos/core/observables.hpp"
#include "drilos/ml/metrics.hpp"
#include "drilos/pipeline/stages.hpp"
#include "drilos/version.hpp"

int main() {
  int failures = 0;
  auto check = [&](bool ok, const char* what) {
    std::printf("%s: %s\n", what, ok ? "ok" : "FAILED");
    failures += ok ? 0 : 1;
  };
  // base: the seed streams are deterministic
  check(drilos::derive_seed(2, 7) == drilos::derive_seed(2, 7) && drilos::derive_seed(2, 7) != drilos::derive_seed(2, 8),
        "base derive_seed");
  // core: one sphere of radius 0.1 m inside a unit box: porosity 1 - 4/3 pi 0.001
  const std::vector<drilos::core::Vec3> c{{0.5, 0.5, 0.5}};
  const std::vector<double> r{0.1};
  const auto por = drilos::core::porosity_in_box(c, r, {0, 0, 0}, {1, 1, 1});
  check(std::abs(por.porosity - (1.0 - 4.0 / 3.0 * std::numbers::pi * 1e-3)) < 1e-12, "core porosity_in_box");
  // ml: a perfect prediction has R² = 1
  Eigen::MatrixXd y(4, 1);
  y << 1, 2, 3, 5;
  check(std::abs(drilos::ml::r2_score(y, y)(0) - 1.0) < 1e-15, "ml r2_score");
  // calib: exact bilinear data f = 2e-5 x (x < 1000), 1e-6 x + 0.019 (x >= 1000)
  std::vector<double> x, f;
  for (int i = 0; i < 40; ++i) {
    x.push_back(100.0 * i);
    f.push_back(x.back() < 1000 ? 2e-5 * x.back() : 1e-6 * x.back() + 0.019);
  }
  const auto fit = drilos::calib::fit_two_segment(x, f);
  check(std::abs(fit.a - 2e-5) < 1e-12 && std::abs(fit.b - 1e-6) < 1e-12, "calib fit_two_segment");
  // pipeline: the installed ci preset reads and validates (10 simulations per sweep)
  const auto preset = drilos::pipeline::load_preset("ci");
  check(preset.sweep.n_simulations == 10, "pipeline load_preset(ci)");
  std::printf("drilos %s\n", drilos::kVersion);
  return failures == 0 ? 0 : 1;
}
