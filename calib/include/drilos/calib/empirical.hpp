#pragma once
// Macro parameters of a treatment (mean and standard error over its samples), the
// interchange between drilos-experiment and drilos-calibrate. CSV layout (empirical.csv
// and data/empirical_table2.csv), one row per (source, treatment), '#' lines are comments:
//
//   source,treatment,n_samples,a_per_Pa,a_se_per_Pa,b_per_Pa,b_se_per_Pa,c,c_se,x_star_Pa,x_star_se_Pa
//
//   source      free label: "empirical", "simulation", "synthetic", "experiment", ...
//   treatment   free label: "matrix", "coated", ...
//   n_samples   number of samples averaged (empty if unknown)
//   a, b [1/Pa], c [-], x_star [Pa]: means; *_se: standard error of the mean (sd / sqrt(n))
// Empty fields are missing values (NaN), e.g. the paper's simulated rows carry no se.
#include <filesystem>
#include <string>
#include <vector>

namespace drilos::calib {

struct MacroParameters {
  std::string source;
  std::string treatment;
  int n_samples = 0;   // 0 = unknown
  double a = 0, se_a = 0;            // [1/Pa]
  double b = 0, se_b = 0;            // [1/Pa]
  double c = 0, se_c = 0;            // [-]
  double x_star = 0, se_x_star = 0;  // [Pa]
};

std::vector<MacroParameters> read_empirical_csv(const std::filesystem::path& path);
// Writes atomically; NaN values become empty fields.
void write_empirical_csv(const std::filesystem::path& path, const std::vector<MacroParameters>& rows,
                         const std::vector<std::string>& comments = {});
// The row with this treatment (and source, unless empty); throws listing what exists.
const MacroParameters& find_row(const std::vector<MacroParameters>& rows, const std::string& source,
                                const std::string& treatment, const std::string& file);

}  // namespace drilos::calib
