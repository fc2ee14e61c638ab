#pragma once
// The run context of a coupled drainage (drainage_run.hpp) and its stages. One pressure step
// reads as the stages called in order over one context (as MuJoCo's mj_step over mjData):
//
//   invade → fluid_forces → equilibrate → retriangulate → observe → checkpoint
//
// Each stage has its own file (stage_<name>.cpp) and touches only the context fields named
// in its comment. open_run() builds the context (model, state, settling, first network) or
// restores it from a checkpoint. The context owns every buffer the stages reuse, so a step
// allocates only inside the libraries it calls (triangulation, invasion).
#include <array>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "drilos/core/bridge.hpp"
#include "drilos/core/dem.hpp"
#include "drilos/core/drainage.hpp"
#include "drilos/core/drainage_run.hpp"
#include "drilos/core/observables.hpp"
#include "drilos/core/pore_network.hpp"
#include "observe.hpp"
#include "run_file.hpp"

namespace drilos::core::run {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Initial geometry of the layers of a coated sample (layer observables, StepRecord).
struct Layers {
  bool present = false;                 // the packing has coating grains
  std::vector<std::uint8_t> interface;  // per particle: 1 = matrix grain of the interface layer
  std::array<double, 3> h0{};           // [m] initial slab, interface, matrix-above heights
};

struct Context {
  // Inputs, constant for the run
  const Packing& packing;
  const SimulationSettings& s;
  const RunOptions& options;
  std::string source;                    // packing name in error messages
  std::string settings_text;             // settings TOML (provenance and checkpoint identity)
  std::filesystem::path checkpoint_path; // out_dir/checkpoint.h5
  bool files = false;                    // outputs are written (out_dir given)
  std::int64_t n_steps = 0;              // pressure steps of the run

  // Mechanics (empty in rigid mode)
  Model model;
  State state;
  std::vector<Vec3> rigid_position;      // [m] positions in rigid mode

  // Pore network of the current positions and its phases; ds.pc is THE current capillary
  // pressure of the run [Pa] (set by invade, carried by every transfer)
  PoreNetwork net;
  DrainageState ds;
  TexturalGroups textural;               // sub-resolution pore groups (empty: model off)
  TexturalCount textural_count;          // elements of `net` the textural model scaled

  // Fluid and bridge forces, written by fluid_forces (buffers reused across steps)
  FluidForceField field;                           // pore and meniscus forces of net and ds
  PoreMoveChanges moved_geometry;                  // what the last kept-cell move recomputed
  std::vector<Vec3> fluid;                         // [N] per particle: pores, menisci, bridges
  std::array<Vec3, 6> fluid_wall{};                // [N] fluid force on each box face
  std::vector<std::array<std::int32_t, 2>> edges;  // dry Delaunay edges (bridge candidates)
  std::optional<BridgeSolver> bridge_solver;       // rupture tables of the current pc

  // Observation
  observe::Observer observer;
  CrackTally cracks;                     // DEM crack records consumed so far
  SpeedStats speeds;                     // |v| over the DEM samples of the current step
  std::vector<std::uint8_t> attached;    // per particle: 1 = part of the sample (scratch)
  double h0 = 0.0;                       // [m] strain observable's initial height
  double h0_surface = 0.0, h0_laser = 0.0;  // [m] both heights' initial values
  double section_z = 0.0;                // [m] fixed section of the section observable
  Layers layers;
  std::array<std::int64_t, 4> classes{};  // throat classes P1..P4 of the initial network
  std::vector<StepRecord> records;        // every finished step
  runfile::RunMeta meta;

  // Step hook scratch (phases on the invaded network)
  std::vector<std::uint8_t> phase_before, trapped_before, phase_invaded;
  double t_network_first = 0.0;  // [s] first network build, charged to the first step
  bool wall_crossing_reported = false;  // pore_network_box has reported a centre past a wall

  Context(const Packing& p, const SimulationSettings& settings, const RunOptions& o)
      : packing(p), s(settings), options(o) {}
  const std::vector<Vec3>& positions() const { return s.rigid ? rigid_position : state.position; }
};

// ---------------------------------------------------------------------------------------
// Opening: validated inputs → model, state, settling (new run) or checkpoint (resume),
// network, initial observables. Returns false when the run was resumed.
// ---------------------------------------------------------------------------------------
void open_run(Context& c);

// ---------------------------------------------------------------------------------------
// The stages of one pressure step, in order
// ---------------------------------------------------------------------------------------

// 1. Invasion with trapping at pc (reads net; writes ds, r.n_invaded, r.breakthrough).
void invade_stage(Context& c, double pc, StepRecord& r);
// 2. Fluid forces: pore pressures, menisci, pendular bridges in drained regions, and the
//    targets of membrane side walls (reads net, ds; writes fluid, fluid_wall, state walls'
//    target stresses, r.n_bridges, r.bridge_force, r.fluid_force). after_move: net was only
//    moved (move_network_stage) since the last call, its cells and phases kept: the pore
//    and meniscus forces of the grains it recomputed are summed again, the others and the
//    bridge candidates kept (the same forces, bit for bit, as a full evaluation).
void fluid_forces_stage(Context& c, StepRecord& r, bool after_move = false);
// 3. Mechanical equilibrium under the fluid forces, which follow the grains (network
//    rebuilt forces-only and forces re-evaluated when a grain moved > fluid_update_displacement
//    × R); writes state, speeds, r.equilibrium_*, r.converged, wall forces.
void equilibrate_stage(Context& c, StepRecord& r, bool follow_fluid = true);
// 4. Rebuild the pore network of the moved packing (full: throat radii for the next
//    invasion; forces_only: during an equilibration) and carry the phases over.
void retriangulate_stage(Context& c, StepRecord& r, bool forces_only);
//    Within an equilibration the network may instead keep its cells and move its geometry
//    to `geometry_position` (the pores of the grains flagged in `moved` recomputed): false,
//    network untouched, when a cell turned over (then rebuild forces-only).
bool move_network_stage(Context& c, StepRecord& r, const std::vector<Vec3>& geometry_position,
                        const std::vector<std::uint8_t>& moved);
// 5. Observables of the step (saturation, strains, layers, cracks, speeds, flow).
void observe_stage(Context& c, StepRecord& r);
// 6. Outputs and checkpoint, atomically (run.h5, curve.csv, checkpoint.h5, frames).
void checkpoint_stage(Context& c, std::int64_t step);

// ---------------------------------------------------------------------------------------
// Shared helpers of the stages
// ---------------------------------------------------------------------------------------

// Box that closes the pore network: the membranes' (or fixed walls') current planes on the
// sides, the bottom wall, and the packing box top raised over any sphere above it [m].
void network_box(const Context& c, Vec3& lo, Vec3& hi);
// The box of the pore network: network_box, with each wall plane moved out past any sphere
// centre that was pushed through it (a sample as soft as E 1e5 Pa under ~8 kPa of suction
// carries it on overlaps of more than a grain radius, and the linear wall contact lets a
// grain of the bottom layer that far in), so that the cells still hold every centre. The
// first such crossing of a run is reported on stderr (c.wall_crossing_reported).
void pore_network_box(Context& c, Vec3& lo, Vec3& hi);
// Its geometric part: each face f of [lo, hi] with walled[f] (f = 2 × axis + 1 for the upper
// face) moved out so that every centre lies at least 1 % of its radius inside. Returns how
// many centres moved a face, and the first one: its face and how far past the original
// plane it is [m] (< 0: short of it by less than the margin).
struct CentresPastWalls {
  std::int64_t count = 0;
  std::int64_t particle = -1;
  int face = -1;
  double depth_m = 0.0;
};
CentresPastWalls enclose_centres(const std::vector<Vec3>& x, const std::vector<double>& R,
                                 const std::array<bool, 6>& walled, Vec3& lo, Vec3& hi);
// Marks the grains that belong to the sample (touching another grain or the bottom wall, and
// not in free flight) in c.attached; rigid mode: all.
void mark_attached(Context& c);
// Heights of the strain observables [m]: whole-surface grid and laser lines.
void surface_heights(Context& c, double& surface, double& laser);
// Reads a checkpoint into the context (identity checked); writes one after `steps` steps.
void read_checkpoint(Context& c);
void write_checkpoint(const Context& c);

}  // namespace drilos::core::run
