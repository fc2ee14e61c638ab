// Stage 3 of a pressure step: DEM steps until mechanical equilibrium under the fluid forces
// (docs/physics.md § equilibrium): the mean unbalanced-force ratio below the tolerance and no
// particle above the max-force bound, checked every check_interval steps after min_steps, or
// the step cap. Particle speeds are sampled at every check (seed Figs. 8–9).
//
// The fluid forces follow the grains (an improvement on the paper's scheme, which holds them
// constant): at a check where a grain has moved more than fluid_update_displacement × R since
// the network was built, the network is rebuilt forces-only (no throat radii: the invasion
// stays once per step, as in the paper), the phases are carried over and the forces
// re-evaluated, and the equilibration goes on. fluid_update_displacement = 0 restores the
// paper's scheme.
//
// Most such updates are set off by a few grains (a loose grain on the surface, a cluster
// settling), and a fresh triangulation of the whole packing for each cost more than the DEM
// (docs/benchmarks.md). So an update keeps the network's cells while it can: the pores of
// the grains that moved more than fluid_geometry_tolerance × R since their geometry was
// computed get the geometry of their current position, the rest keep theirs, and the phases
// stay in their pores. A fresh triangulation (forces-only, phases transferred) is made when a
// grain has moved more than fluid_retriangulate_displacement × R since the last one (a
// rattler, no bond and fewer than four contacts: fluid_retriangulate_rattler_displacement ×
// R), or when a cell turned over (move_pore_network). fluid_retriangulate_displacement = 0:
// every update is a fresh triangulation. Only the forces of the recomputed pores are summed
// again (FluidForceField).
#include <algorithm>
#include <cmath>
#include <limits>

#include "run_context.hpp"

namespace drilos::core::run {
namespace {

// Largest displacement since `anchor` relative to the particle radius [-].
double max_relative_displacement(const std::vector<Vec3>& pos, const std::vector<Vec3>& anchor,
                                 const std::vector<double>& radius) {
  double worst = 0.0;
  for (std::size_t i = 0; i < pos.size(); ++i)
    worst = std::max(worst, (pos[i] - anchor[i]).squaredNorm() / (radius[i] * radius[i]));
  return std::sqrt(worst);
}

// DEM steps within which no grain, at its current speed, moves more than the update
// displacement (fluid_update_displacement × its radius) [-], at least 1.
std::int64_t steps_to_update(const Context& c) {
  double rate = 0.0;  // largest |v| / R [s⁻¹]
  for (std::size_t i = 0; i < c.state.velocity.size(); ++i)
    rate = std::max(rate, c.state.velocity[i].squaredNorm() / (c.packing.radius[i] * c.packing.radius[i]));
  rate = std::sqrt(rate);
  const double steps = c.s.fluid_update_displacement / (rate * c.state.dt_s);
  if (!(steps < 1e12)) return std::numeric_limits<std::int64_t>::max();
  return std::max<std::int64_t>(1, static_cast<std::int64_t>(steps));
}

// The kept cells are too stretched for another update: a grain moved more than the
// retriangulation displacement since they were made, or a rattler more than its own bound.
bool cells_stretched(const Context& c, const std::vector<Vec3>& built) {
  const SimulationSettings& s = c.s;
  const auto& x = c.state.position;
  const auto& R = c.packing.radius;
  const double bound2 = s.fluid_retriangulate_displacement * s.fluid_retriangulate_displacement;
  const double rattler = std::max(s.fluid_retriangulate_rattler_displacement, s.fluid_retriangulate_displacement);
  const double rattler2 = rattler * rattler;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double d2 = (x[i] - built[i]).squaredNorm() / (R[i] * R[i]);
    if (d2 > bound2 && (d2 > rattler2 || !is_rattler(c.model, c.state, i))) return true;
  }
  return false;
}

// A forces update on the kept cells (move_network_stage) when no grain has moved more than
// the retriangulation displacement since they were made: grains that moved more than the
// geometry tolerance since their geometry was computed take their current positions in
// `geometry` (the others keep theirs). False (geometry as it was): triangulate afresh.
bool keep_cells(Context& c, StepRecord& r, std::vector<Vec3>& geometry, const std::vector<Vec3>& built,
                std::vector<std::uint8_t>& moved) {
  const SimulationSettings& s = c.s;
  if (!(s.fluid_retriangulate_displacement > 0.0)) return false;
  const auto& x = c.state.position;
  const auto& R = c.packing.radius;
  if (cells_stretched(c, built)) return false;
  moved.assign(x.size(), 0);
  std::vector<Vec3> trial = geometry;
  const double tol2 = s.fluid_geometry_tolerance * s.fluid_geometry_tolerance;
  for (std::size_t i = 0; i < x.size(); ++i)
    if ((x[i] - geometry[i]).squaredNorm() > tol2 * R[i] * R[i]) {
      moved[i] = 1;
      trial[i] = x[i];
    }
  if (!move_network_stage(c, r, trial, moved)) return false;
  geometry.swap(trial);
  return true;
}

}  // namespace

void equilibrate_stage(Context& c, StepRecord& r, bool follow_fluid) {
  if (c.s.rigid) return;
  const SimulationSettings& s = c.s;
  const auto t0 = Clock::now();
  const double t_other0 = r.t_triangulation + r.t_invasion + r.t_forces;
  const bool follow = follow_fluid && s.retriangulate && s.fluid_update_displacement > 0.0;
  // Positions of the network's geometry (the anchor of the updates) and of its cells
  std::vector<Vec3> anchor, built;
  std::vector<std::uint8_t> moved;
  if (follow) anchor = built = c.state.position;
  std::int64_t done = 0, next_check = std::min(s.equilibrium_check_interval, s.equilibrium_max_steps);
  bool converged = false;
  double ratio = 0.0, max_ratio = 0.0;
  while (done < s.equilibrium_max_steps) {
    // DEM steps to the next check; fewer when a grain is fast enough to move more than the
    // update displacement before it (a grain knocked loose would otherwise fly on under a
    // force that no longer belongs to its position)
    std::int64_t n = next_check - done;
    if (follow) n = std::min(n, steps_to_update(c));
    steps(c.model, c.state, n);
    done += n;
    const bool at_check = done == next_check;
    if (at_check) {
      next_check = std::min(done + s.equilibrium_check_interval, s.equilibrium_max_steps);
      c.speeds.add(c.state.velocity);
      if (done >= s.equilibrium_min_steps) {
        ratio = unbalanced_force_ratio(c.model, c.state);
        max_ratio = max_unbalanced_force_ratio(c.model, c.state);
      }
    }
    // Equilibrium first: a state balanced under the forces it ran with ends the step even
    // when a grain (a rattler bouncing in its pore) is due an update — with the update first,
    // such a grain skipped every check of the paper matrix at 8.4 kPa but the last, where no
    // update is made: 20 000 DEM steps (the cap), 1199 updates, ratios 0.0009 and 0.28 there
    if (at_check && done >= s.equilibrium_min_steps && ratio < s.equilibrium_tolerance &&
        max_ratio < s.equilibrium_max_force_ratio) {
      converged = true;
      break;
    }
    // Forces follow the grains: rebuild (forces only), transfer, re-evaluate, go on
    if (follow && done < s.equilibrium_max_steps &&
        max_relative_displacement(c.state.position, anchor, c.packing.radius) > s.fluid_update_displacement) {
      const bool kept = keep_cells(c, r, anchor, built, moved);
      if (!kept) {
        retriangulate_stage(c, r, true);
        anchor = built = c.state.position;
        ++r.network_rebuilds;
      }
      fluid_forces_stage(c, r, kept);
      ++r.network_updates;
    }
  }
  r.equilibrium_steps = done;
  r.converged = converged || s.equilibrium_max_steps == 0;
  r.unbalanced_ratio = ratio;
  r.max_force_ratio = max_ratio;
  r.time_s = c.state.time_s;
  for (int w = 0; w < 6; ++w) r.wall_force[static_cast<std::size_t>(w)] = c.state.walls[static_cast<std::size_t>(w)].force_N;
  // DEM time excludes the network updates and force evaluations made within it
  r.t_dem += seconds_since(t0) - (r.t_triangulation + r.t_invasion + r.t_forces - t_other0);
}

}  // namespace drilos::core::run
