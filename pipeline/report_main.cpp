// drilos-report: pipeline output folder → report.md, report.json (+ figures/).
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "drilos/base/main.hpp"
#include "drilos/core/version.hpp"
#include "drilos/pipeline/report.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"drilos-report: tables and figures of a pipeline output folder"};
  std::string dir;
  drilos::pipeline::ReportOptions o;
  bool no_figures = false;
  app.add_option("dir", dir, "output folder of `drilos run`")->required();
  app.add_option("--empirical", o.empirical, "empirical CSV (default data/empirical_table2.csv)");
  app.add_option("--empirical-source", o.empirical_source, "source label of the empirical rows")->capture_default_str();
  app.add_flag("--no-figures", no_figures, "no figure data or gnuplot");
  app.set_version_flag("--version", drilos::core::version_string());
  if (const int rc = drilos::cli::parse(app, argc, argv); rc >= 0) return rc;
  o.figures = !no_figures;
  drilos::pipeline::write_report(dir, o, std::cout);
  std::cout << "wrote " << dir << "/report.md and report.json\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return drilos::run_guarded([&] { return run(argc, argv); });
}
