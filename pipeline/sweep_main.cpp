// drilos-sweep: packing + config [sweep] (and [drainage], [dem], [materials.*]) → DIR/sweep.h5
// and DIR/runs/run_NNNNN.h5 (one per simulation; a rerun resumes).
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "cli_checks.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/folder_lock.hpp"
#include "drilos/base/main.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/packing.hpp"
#include "drilos/core/packing_input.hpp"
#include "drilos/core/version.hpp"
#include "drilos/pipeline/stages.hpp"
#include "drilos/pipeline/sweep.hpp"
#include "drilos/pipeline/sweep_mpi.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"drilos-sweep: drainage simulations over drawn micro parameters → sweep.h5"};
  std::string packing_path, config = "demo", out = "sweep", material;
  int jobs = -1;
  std::int64_t n = -1, stop_after = -1;
  bool quiet = false;
  app.add_option("packing", packing_path, "packing.h5 (or a text packing)")->required();
  app.add_option("--preset,--config", config,
                 "preset name or TOML file with [sweep], [drainage], [dem], [materials.*] (--config is the same option)")
      ->capture_default_str();
  app.add_option("--out", out, "sweep folder (runs/ and sweep.h5)")->capture_default_str();
  app.add_option("--material", material, "varied material: matrix or coating (overrides [sweep] material)");
  app.add_option("--jobs", jobs, "simulations at a time (overrides [sweep] jobs; 0 = all cores)")
      ->check(drilos::cli::Integer(0, 4096));
  app.add_option("-n,--simulations", n, "number of simulations (overrides [sweep] n_simulations)")
      ->check(drilos::cli::Integer(1, INT64_MAX));
  app.add_option("--stop-after", stop_after, "stop after this many new simulations (testing resume)")
      ->check(drilos::cli::Integer(0, INT64_MAX));
  app.add_flag("--quiet", quiet, "no progress lines");
  app.set_version_flag("--version", drilos::core::version_string());
  if (const int rc = drilos::cli::parse(app, argc, argv); rc >= 0) return rc;
  namespace core = drilos::core;
  namespace pl = drilos::pipeline;
  // The whole document is strict: every section a preset may hold is read, then finish()
  auto doc = drilos::ConfigFile::load(core::resolve_preset(config));
  (void)core::read_packing_settings(doc.table("packing"));
  core::SimulationSettings sim;
  core::read_simulation_settings(doc, sim);
  pl::SweepSettings s = pl::read_sweep_settings(doc.table("sweep"));
  // The other stages' sections are checked too: a typo anywhere is an error
  (void)pl::read_train_settings(doc.table("train"));
  (void)pl::read_calibrate_settings(doc.table("calibrate"));
  (void)pl::read_pipeline_settings(doc.table("pipeline"));
  doc.finish();
  if (!material.empty()) s.material = pl::material_from_name(material, "--material");
  if (jobs >= 0) s.jobs = jobs;
  if (n >= 0) s.n_simulations = n;
  pl::validate(s, "command line / [sweep]");
  if (!std::filesystem::exists(packing_path))
    drilos::fail(packing_path, "packing", "no such file", "a packing.h5 from drilos-pack or a text packing");
  const auto packing = core::load_packing(packing_path);
  pl::check_observables(packing, sim, packing_path);
  const drilos::FolderLock lock(out);
  const auto r = pl::run_sweep(packing, sim, s,
                               {.sweep_dir = out, .packing_hash = core::file_hash(packing_path),
                                .packing_source = packing_path, .stop_after = stop_after, .quiet = quiet});
  std::cout << "drilos-sweep: " << r.records.size() << "/" << s.n_simulations << " finished (" << r.n_run_now
            << " now), " << r.n_ok << " ok, " << r.n_failed << " failed"
            << (r.complete ? ", wrote " + r.sweep_file.string() : ", incomplete: rerun to resume") << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  drilos::pipeline::mpi::Session mpi(argc, argv);  // under mpirun: ranks > 0 run shares of the sweeps
  if (!mpi.root()) return mpi.serve();
  return drilos::run_guarded([&] { return run(argc, argv); });
}
