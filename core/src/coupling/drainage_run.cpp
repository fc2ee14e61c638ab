// The coupled DEM–2PFV drainage (drainage_run.hpp): open the run, then for every capillary
// pressure step the named stages of run_context.hpp over one context,
//   invade → fluid_forces → equilibrate → retriangulate → observe → checkpoint.
#include "drilos/core/drainage_run.hpp"

#include <cstdio>
#include <span>

#include "drilos/base/atomic_file.hpp"
#include "drilos/base/hash.hpp"
#include "run_context.hpp"

namespace drilos::core {
namespace {

std::uint64_t run_hash(const std::vector<Vec3>& pos, const DrainageState& ds, std::uint64_t dem_hash) {
  Hasher h;
  h.value(dem_hash);
  for (const Vec3& x : pos) h.bytes(x.data(), 3 * sizeof(double));
  h.add(std::span<const std::uint8_t>(ds.phase));
  h.add(std::span<const std::uint8_t>(ds.trapped));
  return h.digest();
}

void print_progress(const run::Context& c, const StepRecord& r) {
  std::fprintf(stderr, "step %lld/%lld  pc %.0f Pa  Sw %.4f  strain %.3e  DEM steps %lld%s\n",
               static_cast<long long>(r.step + 1), static_cast<long long>(c.n_steps), r.pc, r.saturation,
               r.strain, static_cast<long long>(r.equilibrium_steps), r.converged ? "" : " (cap)");
}

RunResult result_of(const run::Context& c) {
  RunResult out;
  out.steps = c.records;
  out.completed = static_cast<std::int64_t>(c.records.size()) == c.n_steps;
  out.initial_height = c.h0;
  out.throat_class_count = c.classes;
  std::int64_t total = 0;
  for (auto k : c.classes) total += k;
  for (std::size_t m = 0; m < 4; ++m)
    out.throat_class_fraction[m] = total ? static_cast<double>(c.classes[m]) / static_cast<double>(total) : 0.0;
  out.settle_cracks = c.meta.settle_cracks;
  out.final_hash = run_hash(c.positions(), c.ds, c.s.rigid ? 0 : state_hash(c.state));
  out.final_phase = c.ds.phase;
  out.final_position = c.positions();
  return out;
}

}  // namespace

std::string curve_csv(const std::vector<StepRecord>& steps) { return runfile::curve_csv(steps); }

RunResult run_drainage(const Packing& packing, const SimulationSettings& settings, const RunOptions& options) {
  run::Context c(packing, settings, options);
  run::open_run(c);
  std::int64_t done_here = 0;
  for (std::int64_t k = static_cast<std::int64_t>(c.records.size()); k < c.n_steps; ++k) {
    if (options.stop_after >= 0 && done_here >= options.stop_after) break;
    StepRecord r;
    r.step = k;
    r.t_triangulation = c.t_network_first;
    c.t_network_first = 0.0;
    c.speeds.clear();
    run::invade_stage(c, settings.drainage.pc_steps[static_cast<std::size_t>(k)], r);
    run::fluid_forces_stage(c, r);
    run::equilibrate_stage(c, r);
    if (!settings.rigid && settings.retriangulate) run::retriangulate_stage(c, r, false);
    run::observe_stage(c, r);
    c.records.push_back(r);
    ++done_here;
    if (options.on_step)
      options.on_step(StepView{c.records.back(), c.net, c.ds, c.positions(), c.phase_before, c.trapped_before,
                               c.phase_invaded});
    run::checkpoint_stage(c, k);
    if (!options.quiet) print_progress(c, c.records.back());
  }
  // A run resumed after it had finished still rewrites its outputs (idempotent)
  if (c.files && done_here == 0 && static_cast<std::int64_t>(c.records.size()) == c.n_steps) {
    c.meta.completed = true;
    runfile::write_run_h5(options.out_dir / "run.h5", c.records, c.meta);
    write_text_atomic(options.out_dir / "curve.csv", runfile::curve_csv(c.records));
  }
  return result_of(c);
}

}  // namespace drilos::core
