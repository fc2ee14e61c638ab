// drilos-experiment: drainage-experiment files (manifest + laser + tensiometer CSV) ->
// empirical.csv (a, b, c, x* mean and se per treatment), per-sample fits; or, with
// --synthesize, writes a SYNTHETIC example experiment generated from a table of means/se.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "drilos/base/error.hpp"
#include "drilos/calib/empirical.hpp"
#include "drilos/calib/experiment.hpp"
#include "drilos/calib/synthesis.hpp"
#include "cli_checks.hpp"
#include "drilos/base/main.hpp"
#include "drilos/core/version.hpp"

namespace fs = std::filesystem;
using namespace drilos::calib;

namespace {

int run(int argc, char** argv) {
  CLI::App app{"drilos-experiment: strain-pressure curves of drainage experiments -> empirical.csv"};
  std::string manifest, out = "empirical.csv", samples_out, source = "experiment";
  std::string curves_dir;
  ProcessingSettings ps;
  std::string synth_dir, table = std::string(DRILOS_SOURCE_DIR) + "/data/empirical_table2.csv",
              table_source = "empirical";
  std::vector<std::string> treatments{"matrix", "coated"};
  SynthesisSettings ss;
  app.add_option("manifest", manifest, "manifest CSV: sample,treatment,laser,tensiometer,initial_height_mm[,clock_offset_s][,t_start_s][,t_end_s]");
  app.add_option("-o,--output", out, "empirical CSV to write (mean and se per treatment)");
  app.add_option("--samples", samples_out, "per-sample fits CSV to write");
  app.add_option("--curves", curves_dir, "folder for one smoothed curve + fit CSV per sample");
  app.add_option("--source", source, "label of the rows in the output");
  app.add_option("--window", ps.moving_average_window, "moving-average window [scans, odd]")->capture_default_str();
  app.add_option("--clock-offset", ps.clock_offset_s,
                 "default tensiometer clock offset [s]: laser time = tensiometer time + offset")
      ->capture_default_str();
  app.add_option("--pressure-scale", ps.pressure_scale,
                 "factor turning the tensiometer column into suction [Pa] (-1: negative readings, -100: hPa)")
      ->capture_default_str();
  app.add_option("--reference-window", ps.reference_window_s, "reference-height window at the start [s]")
      ->capture_default_str();
  app.add_option("--min-points", ps.fit.min_points_per_segment, "points required on each side of x*")
      ->capture_default_str();
  app.add_option("--x-star-min", ps.fit.x_star_min, "lower end of the breakpoint search [Pa]");
  app.add_option("--x-star-max", ps.fit.x_star_max, "upper end of the breakpoint search [Pa]");
  // Synthetic example experiment
  app.add_option("--synthesize", synth_dir, "write a SYNTHETIC experiment into this folder instead");
  app.add_option("--table", table, "synthesis: table of means and se (empirical.csv layout)")->capture_default_str();
  app.add_option("--table-source", table_source, "synthesis: source of the rows to use")->capture_default_str();
  app.add_option("--treatments", treatments, "synthesis: treatments to generate")->delimiter(',')->capture_default_str();
  app.add_option("--seed", ss.seed, "synthesis: seed of every random choice")->capture_default_str()->check(drilos::cli::Seed());
  app.add_option("--n-samples", ss.n_samples, "synthesis: samples per treatment")->capture_default_str();
  app.add_option("--synthetic-clock-offset", ss.clock_offset_s, "synthesis: tensiometer clock offset [s]")
      ->capture_default_str();
  app.add_option("--laser-noise", ss.laser_noise_mm, "synthesis: laser noise sd [mm]")->capture_default_str();
  app.add_option("--max-suction", ss.max_suction_Pa, "synthesis: end of the ramp [Pa]")->capture_default_str();
  app.set_version_flag("--version", drilos::core::version_string());
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  // Synthesis mode
  if (!synth_dir.empty()) {
    const auto rows = read_empirical_csv(table);
    std::vector<MacroParameters> targets;
    for (const auto& t : treatments) targets.push_back(find_row(rows, table_source, t, table));
    const auto truth = synthesize_experiment(synth_dir, targets, ss);
    std::printf("wrote SYNTHETIC experiment: %zu samples (%s/manifest.csv, truth.csv), seed %llu\n", truth.size(),
                synth_dir.c_str(), static_cast<unsigned long long>(ss.seed));
    return 0;
  }
  if (manifest.empty()) drilos::fail("command line", "", "no manifest", "a manifest CSV or --synthesize DIR");

  // Every sample: align, strain, smooth, fit
  const auto entries = read_manifest(manifest);
  std::vector<SampleResult> results;
  for (const auto& e : entries) results.push_back(process_sample(e, ps));
  const auto summary = summarize(results, source);
  // Outputs, each written atomically
  write_empirical_csv(out, summary,
                      {"drilos-experiment " + manifest + " (window " + std::to_string(ps.moving_average_window) +
                       " scans, min " + std::to_string(ps.fit.min_points_per_segment) + " points per segment)",
                       "se = sample sd / sqrt(n) over the samples of a treatment"});
  if (!samples_out.empty()) write_samples_csv(samples_out, results);
  if (!curves_dir.empty()) {
    fs::create_directories(curves_dir);
    for (const auto& r : results) write_curve_csv(fs::path(curves_dir) / (r.sample + ".csv"), r);
  }
  std::printf("%-10s %3s %12s %10s %12s %10s %10s %9s %8s %7s\n", "treatment", "n", "a [1/Pa]", "se", "b [1/Pa]",
              "se", "c [-]", "se", "x* [Pa]", "se");
  for (const auto& m : summary)
    std::printf("%-10s %3d %12.4g %10.3g %12.4g %10.3g %10.4g %9.3g %8.0f %7.0f\n", m.treatment.c_str(), m.n_samples,
                m.a, m.se_a, m.b, m.se_b, m.c, m.se_c, m.x_star, m.se_x_star);
  std::printf("wrote %s\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return drilos::run_guarded([&] { return run(argc, argv); });
}
