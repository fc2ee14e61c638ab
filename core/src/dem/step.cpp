// One DEM step as its list of stages, and the quasi-static equilibration loop.
#include <algorithm>
#include <limits>

#include "dem/dem_internal.hpp"
#include "drilos/base/error.hpp"

namespace drilos::core {

// update_neighbours → contact_forces → integrate → apply_walls, fused into one parallel
// region per neighbour list (detail::run_steps, step_loop.cpp)
void step(const Model& model, State& state) { detail::run_steps(model, state, 1); }

void steps(const Model& model, State& state, std::int64_t n) { detail::run_steps(model, state, n); }

EquilibriumReport equilibrate(const Model& model, State& state, const EquilibriumSettings& settings) {
  if (!(settings.tolerance > 0.0)) fail("equilibrate", "tolerance", std::to_string(settings.tolerance), "> 0");
  if (settings.check_interval < 1)
    fail("equilibrate", "check_interval", std::to_string(settings.check_interval), ">= 1");
  if (settings.max_steps < 0 || settings.min_steps < 0)
    fail("equilibrate", "max_steps/min_steps", "a negative count", ">= 0");
  EquilibriumReport report;
  report.ratio = std::numeric_limits<double>::infinity();
  // Step, checking the unbalanced-force ratio every check_interval steps (from min_steps);
  // the steps between two checks in one call (one parallel region per neighbour list)
  const std::int64_t ci = settings.check_interval;
  while (report.steps < settings.max_steps) {
    std::int64_t next = (report.steps / ci + 1) * ci;
    if (next < settings.min_steps) next = (settings.min_steps + ci - 1) / ci * ci;
    const std::int64_t n = std::min(next, settings.max_steps) - report.steps;
    steps(model, state, n);
    report.steps += n;
    if (report.steps >= settings.min_steps && report.steps % settings.check_interval == 0) {
      report.ratio = unbalanced_force_ratio(model, state);
      if (report.ratio < settings.tolerance) {
        report.converged = true;
        return report;
      }
    }
  }
  if (report.steps > 0) report.ratio = unbalanced_force_ratio(model, state);
  report.converged = report.ratio < settings.tolerance;
  return report;
}

}  // namespace drilos::core
