#pragma once
// The report stage: from a pipeline output folder (layout in stages.hpp), report.md and
// report.json with the calibrated micro parameters next to the paper's (§3.2), a, b, c of
// the re-simulation against the empirical values (Table 2), forest R² and importances per
// output (Fig. 7), crack counts and failed simulations; figure data (figures/*.dat) with
// gnuplot scripts, rendered to PNG when gnuplot is on PATH (else a printed note).
#include <filesystem>
#include <iosfwd>
#include <string>

namespace drilos::pipeline {

struct ReportOptions {
  bool figures = true;          // write figure data/scripts and render them if gnuplot exists
  std::string empirical;        // empirical CSV ("" = data/empirical_table2.csv)
  std::string empirical_source = "empirical";
};

// Writes dir/report.md and dir/report.json (atomically). Throws drilos::Error naming the
// missing file when `dir` holds no finished stage.
void write_report(const std::filesystem::path& dir, const ReportOptions& options, std::ostream& log);

// The first `gnuplot` on PATH ("" if none).
std::filesystem::path find_gnuplot();

}  // namespace drilos::pipeline
