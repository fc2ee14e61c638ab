#pragma once
// The coupled DEM–2PFV drainage run (seed paper §2.2, docs/physics.md §4–6): for each capillary
// pressure step,
//   invade (with trapping) → fluid forces (pore pressures, menisci, pendular bridges) into
//   State::external_force → equilibrate (DEM) → re-triangulate the moved packing →
//   transfer phases, re-evaluate reservoirs and trapping → observe → checkpoint.
// `rigid` skips the DEM (and the re-triangulation: nothing moves): the pure-invasion pc–Sw
// curve of any packing.
//
// Outputs in `out_dir` (layouts in docs/formats.md §3), all written atomically after every
// pressure step: run.h5 (per-step observables, per-run throat distribution, provenance),
// curve.csv (one line per step, units in the header), checkpoint.h5 (DEM state, drainage
// state, finished steps), and optional ParaView frames frames/particles_NNNN.vtp,
// frames/pores_NNNN.vtp. An interrupted run restarted with `resume` continues after the
// last finished step and gives the same result as an uninterrupted run.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "drilos/core/bridge.hpp"
#include "drilos/core/dem.hpp"
#include "drilos/core/drainage.hpp"
#include "drilos/core/packing_data.hpp"
#include "drilos/core/pore_network.hpp"

namespace drilos {
class ConfigFile;
}

namespace drilos::core {

// ---------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------

// DEM numerics of a drainage run: the engine defaults plus gravity (−9.81 m s⁻² along z, the
// air face on top), which brings particles knocked loose (rattlers) back onto the sample
// instead of letting them drift off undamped (Cundall damping vanishes with the force); and
// the coating's grains at the matrix's time step (match_matrix_time_step): a stiff coating
// under a soft matrix otherwise shortens the step of the whole sample, and the matrix's
// equilibration at each pressure step hits the step cap.
inline DemSettings coupled_dem_settings() {
  DemSettings d;
  d.gravity_m_s2 = Vec3(0.0, 0.0, -9.81);
  d.match_matrix_time_step = true;
  return d;
}

// Lateral (x, y) boundaries of the DEM sample.
enum class LateralBoundary : std::uint8_t {
  // Rigid frictionless side walls: an oedometer (YADE's drainage example, the paper's model).
  kFixed = 0,
  // Laterally unconfined sample, as the sand-box cube taped with PTFE (paper §2.3–2.5): each
  // side is a membrane without stiffness, a wall servo-controlled so that the grains push on
  // it exactly as hard as the fluid pulls it in (pc × its water-wetted area, from the pore
  // pressures of the boundary pores; 0 where those pores hold air). The side faces still
  // close the pore network at the membranes' current positions.
  kMembrane = 1,
};
// The height behind the strain (seed Eq. 7).
enum class StrainObservable : std::uint8_t {
  kSurface = 0,  // whole top surface: mean height over a dense grid on the central face
  kLaser = 1,    // the laser lines (laser_points × laser_lines), as the experiment's sensor
};
std::string lateral_name(LateralBoundary b);
std::string strain_name(StrainObservable o);

struct SimulationSettings {
  // Invasion: γ [N/m], pc steps [Pa] (default 50 … 10 000 in 50 Pa steps), reservoir faces
  DrainageSettings drainage;
  // Mechanical equilibrium after each pressure step (docs/physics.md §2.1)
  double equilibrium_tolerance = 0.01;            // unbalanced-force ratio to reach [-]
  std::int64_t equilibrium_check_interval = 100;  // DEM steps between checks
  std::int64_t equilibrium_max_steps = 100'000;   // step cap per pressure step
  std::int64_t equilibrium_min_steps = 0;         // steps always taken first
  // ... and no single particle may carry more than this |resultant| / mean contact force:
  // a grain knocked loose and still driven by a fluid force is not in equilibrium, whatever
  // the mean says (the mean criterion alone let such grains fly off). inf: no bound.
  double equilibrium_max_force_ratio = 1.0;
  // Fluid forces follow the grains (improves on docs/physics.md §5.3 / YADE, which hold them constant
  // through the equilibration): when, at an equilibrium check, a particle has moved more than
  // this fraction of its radius since the pore network was built, the network is rebuilt
  // from the current positions (without throat radii), phases are transferred and the fluid
  // and bridge forces re-evaluated, within the pressure step [-]. The invasion stays once
  // per pressure step, as in the paper.
  // 0: forces constant through the equilibration (the paper's scheme).
  double fluid_update_displacement = 0.1;
  // Such an update keeps the network's cells while it can (move_pore_network): the geometry
  // moves with the grains and the phases stay in their pores; the network is triangulated
  // afresh (and the phases transferred) only when a grain has moved more than this fraction
  // of its radius since the last triangulation, or a cell turned over [-]. The cells only
  // have to stay valid (oriented); the bound limits how stretched a kept cell can get (its
  // facet areas, hence its forces) and how far the point location of the next transfer, in
  // the triangulation's old points, can be off. 2 R failed at the soft end of the demo (E 1e5,
  // σt 1e5 Pa: a grain pushed through the floor by the forces of stretched cells); 0.5 R ran.
  // The full network of each pressure step (throat radii for the invasion) is always a fresh
  // triangulation. 0: every update is a fresh triangulation (the former scheme, bit for bit).
  double fluid_retriangulate_displacement = 0.5;
  // ... except for a rattler (is_rattler, dem.hpp: no intact bond, fewer than four touching
  // contacts), which may move this fraction of its radius before the cells are made afresh
  // [-] (at most fluid_retriangulate_displacement: no exception). After air entry
  // most fresh triangulations of the paper matrix were set off by one freed grain bouncing
  // in a drained pore at ~1 m/s under a meniscus force of ~3000 times its weight, a grain
  // whose stretched cells load nothing else (docs/coupling.md § What one pressure step does).
  double fluid_retriangulate_rattler_displacement = 2.0;
  // ... and at a kept-cell update only the pores of grains that moved more than this fraction
  // of their radius since their geometry was computed are recomputed; the others keep the
  // geometry of their last position [-] (< fluid_update_displacement; 0: every grain that
  // moved at all).
  double fluid_geometry_tolerance = 0.02;
  LateralBoundary lateral = LateralBoundary::kFixed;
  bool rigid = false;          // particles fixed: invasion only
  bool settle = true;          // equilibrate under gravity at pc = 0 before the first step (h0 after it)
  bool retriangulate = true;   // rebuild the pore network after each equilibration
  // Entry radius of the throats with a box-face vertex, for every network build of the run
  // (PoreNetworkSettings::wall_throat_radius): ms_p (exact for a flat wall) or inscribed
  // (YADE's choice; for comparisons with YADE). TOML [drainage] wall_throat_radius.
  WallThroatRadius wall_throat_radius = WallThroatRadius::ms_p;
  // Pendular bridges at contacts whose surrounding pores have all drained (docs/physics.md §5.3)
  bool bridges = true;
  BridgeLaw bridge_law = BridgeLaw::laplace_young;
  // Sub-resolution pores inside the aggregates and the coating (drainage.hpp TexturalPores):
  // TOML [drainage] textural_pores, textural_coarse_diameter, textural_fine_diameter,
  // textural_coating_diameter [m].
  TexturalPores textural;
  // Micro parameters, index = material id (kMatrix, kCoating); DEM numerics
  std::vector<MaterialParams> materials = {MaterialParams{}, MaterialParams{}};
  DemSettings dem = coupled_dem_settings();
  // Observables (docs/physics.md §6); the costly ones can be switched off
  int laser_points = 640;       // points of the virtual laser line [-]
  // Parallel laser lines across the top, evenly spaced in y, their points averaged together
  // [-]. 1 = the experiment's single line through the centre (docs/physics.md §6). A small sample
  // (a few aggregates across) has so few grains under one line that one grain moving
  // under or out of it shifts the mean by ~1e-3 of the height; more lines sample the
  // whole surface.
  int laser_lines = 1;
  // Strain from the whole top surface (default) or the laser lines. The surface is sampled
  // on a surface_grid × surface_grid grid of vertical rays over the central surface_fraction
  // of the top face (in x and y); each ray reads the highest grain cap it meets, of grains
  // attached to the sample (touching another grain or the bottom wall, not in free flight).
  StrainObservable strain = StrainObservable::kSurface;
  int surface_grid = 48;          // rays per side [-]
  double surface_fraction = 0.6;  // central fraction of the face's width covered [-]
  bool permeability = true;     // vertical permeability of the water-filled network
  bool tortuosity = true;       // geometric tortuosity, top → bottom
  bool section = true;          // inter-aggregate pore area on the mid-height section
  double section_pixel_m = 3e-6;  // pixel of the section [m] (paper: 3 µm)
  // ParaView frames: pressure-step indices (0-based) to write; every_n > 0 adds every n-th
  std::vector<std::int64_t> frames;
  std::int64_t frame_every = 0;
};

// Reads the [drainage], [dem] and [materials.matrix] / [materials.coating] sections of a
// TOML document into `s` (keys not given keep their value in `s`). Does not call finish():
// the caller does, after every stage has read its sections. Errors name file and key.
void read_simulation_settings(ConfigFile& doc, SimulationSettings& s);
// Loads a TOML file holding only those sections (unknown keys → drilos::Error).
SimulationSettings load_simulation_settings(const std::filesystem::path& path);
// Throws drilos::Error naming the field (pc list not strictly increasing, no or equal
// reservoir faces, γ ≤ 0, non-positive stiffness, …).
void validate(const SimulationSettings& s);
// Settings as TOML text (provenance; read back by read_simulation_settings).
std::string settings_toml(const SimulationSettings& s);
// Face name ("xmin" … "zmax") ↔ BoxFace.
std::int32_t face_from_name(const std::string& name, const std::string& where);
std::string face_name(std::int32_t face);
// Comma-separated face names ("zmax,xmin") ↔ face_bit() mask.
std::uint8_t face_mask_from_names(const std::string& names, const std::string& where);
std::string face_mask_names(std::uint8_t mask);

// ---------------------------------------------------------------------------------------
// Per-step record
// ---------------------------------------------------------------------------------------

struct StepRecord {
  std::int64_t step = 0;           // pressure-step index (0-based)
  double pc = 0.0;                 // [Pa] capillary pressure
  double saturation = 0.0;         // [-] water saturation Sw after the step
  double height = 0.0;             // [m] mean top-surface height (the strain observable's)
  double strain = 0.0;             // [-] true vertical strain ln(h0/h) (seed Eq. 7, shrinkage > 0)
  double strain_surface = 0.0;     // [-] the same from the whole-surface grid
  double strain_laser = 0.0;       // [-] the same from the laser lines
  // Layers of a coated sample (NaN without coating), heights from particle centres: the slab
  // (coating grains, 2 × mean centre height above the floor), the interface layer (matrix
  // grains that started within one matrix grain diameter of the slab top: from the slab top
  // to their mean centre height) and the matrix above it (from there to the top surface).
  double strain_slab = 0.0;        // [-] ln(h0/h) of each layer
  double strain_interface = 0.0;   // [-]
  double strain_matrix = 0.0;      // [-]
  double saturation_slab = 0.0;    // [-] Sw of the pores whose centre lies in the slab
  double interface_stress = 0.0;   // [Pa] Σ |F_z| of coating–matrix contacts / box area
  double porosity = 0.0;           // [-] in the initial box below the current height
  std::array<std::int64_t, 4> cracks_new{};  // tensile-matrix, tensile-coating, shear-matrix, shear-coating
  std::array<std::int64_t, 4> cracks_cum{};  // cumulative, same order
  double crack_area_new = 0.0;     // [m²]
  double crack_area_cum = 0.0;     // [m²]
  double speed_mean = 0.0;         // [m/s] mean particle speed over the step's DEM samples
  double speed_std = 0.0;          // [m/s] its spread (standard deviation)
  std::int64_t equilibrium_steps = 0;  // DEM steps used
  bool converged = true;           // false: hit the step cap
  double unbalanced_ratio = 0.0;   // [-] at the end of the step
  double max_force_ratio = 0.0;    // [-] largest particle resultant / mean contact force, at the end
  std::int64_t network_updates = 0;  // fluid-force updates during the equilibration (network moved or rebuilt)
  std::int64_t network_rebuilds = 0; // ... of them on a fresh triangulation (the others kept the cells)
  std::int64_t n_invaded = 0;      // pores drained at this step
  std::int64_t n_trapped_water = 0;  // trapped water pores after the step
  std::int64_t n_textural_pores = 0;    // pores of the step's network with textural radii
  std::int64_t n_textural_throats = 0;  // throats of it with textural radii (0: model off)
  bool breakthrough = false;       // air reached the water reservoir side
  std::int64_t n_bridges = 0;      // pendular bridges applied
  double bridge_force = 0.0;       // [N] sum of bridge force magnitudes
  Vec3 fluid_force = Vec3::Zero(); // [N] Σ external (fluid + bridge) force on the particles
  std::array<double, 6> wall_force{};  // [N] compressive force of the particles on each wall
  double permeability = 0.0;       // [m²] vertical, water-filled network (NaN: not computed)
  double tortuosity = 0.0;         // [-] geometric, top → bottom (NaN: not computed / no path)
  double section_inter_area = 0.0; // [m²] inter-aggregate pores on the mid section (NaN: off)
  double time_s = 0.0;             // [s] DEM time at the end of the step
  // Wall-clock split of this step [s]
  double t_triangulation = 0.0, t_entry = 0.0, t_invasion = 0.0, t_forces = 0.0, t_dem = 0.0,
         t_observe = 0.0;
};

// ---------------------------------------------------------------------------------------
// Running
// ---------------------------------------------------------------------------------------

// What a step hook sees (tests, tools): the record, the network and drainage state after the
// step, and the phases of the network the invasion ran on, before and after the invasion.
struct StepView {
  const StepRecord& record;
  const PoreNetwork& network;          // after re-triangulation
  const DrainageState& drainage;       // after transfer to `network`
  const std::vector<Vec3>& position;   // [m] particle centres after equilibrium
  const std::vector<std::uint8_t>& phase_before;    // on the invaded network, before invade
  const std::vector<std::uint8_t>& trapped_before;  // idem
  const std::vector<std::uint8_t>& phase_invaded;   // idem, right after invade
};

struct RunOptions {
  std::filesystem::path out_dir;     // where run.h5, curve.csv, checkpoint.h5 go ("" = no files)
  bool resume = false;               // continue from out_dir/checkpoint.h5
  std::int64_t stop_after = -1;      // ≥ 0: stop after this many steps in this call (tests)
  std::string packing_source;        // provenance: file name
  std::string packing_hash;          // provenance: hash of the packing file
  bool quiet = true;                 // progress lines on stderr when false
  std::function<void(const StepView&)> on_step;  // called after every finished step
};

struct RunResult {
  std::vector<StepRecord> steps;     // every finished step (including resumed ones)
  bool completed = false;            // all pc steps done
  double initial_height = 0.0;       // [m] h0
  std::array<std::int64_t, 4> throat_class_count{};  // P1..P4 of the initial network
  std::array<double, 4> throat_class_fraction{};
  std::array<std::int64_t, 4> settle_cracks{};  // bonds broken while settling (before step 0),
                                                // included in every step's cracks_cum
  std::uint64_t final_hash = 0;      // DEM state hash ⊕ phases (determinism checks)
  std::vector<std::uint8_t> final_phase;  // per pore of the final network
  std::vector<Vec3> final_position;       // [m]
};

// Runs (or resumes) the drainage of `packing`. Throws drilos::Error on an empty packing,
// invalid settings, or a checkpoint that does not belong to this packing and settings.
RunResult run_drainage(const Packing& packing, const SimulationSettings& settings,
                       const RunOptions& options = {});

// ---------------------------------------------------------------------------------------
// Stages (exposed for tests and benchmarks)
// ---------------------------------------------------------------------------------------

// Pairs (i < j) of particles joined by a Delaunay edge all of whose incident pores hold
// air: candidates for pendular bridges (docs/physics.md §5.3). Edges to box faces are left out.
void dry_edges(const PoreNetwork& network, const std::vector<std::uint8_t>& phase,
               std::vector<std::array<std::int32_t, 2>>& out);

struct BridgeSummary {
  std::int64_t n_bridges = 0;
  double total_force = 0.0;  // [N] Σ |F|
};
// Adds the bridge force at suction `pc` [Pa] of every dry edge within its rupture distance
// to `force` (n_particles), equal and opposite on the two spheres.
BridgeSummary add_bridge_forces(const std::vector<std::array<std::int32_t, 2>>& edges,
                                const std::vector<Vec3>& position, const std::vector<double>& radius,
                                double pc, double gamma, BridgeLaw law, std::vector<Vec3>& force);
// The same with a solver kept by the caller (its suction, surface tension and law): calls
// repeated at one suction, e.g. after each network rebuild during an equilibration, reuse its
// per-radius-pair rupture tables (~60 meniscus shapes per pair) instead of rebuilding them.
BridgeSummary add_bridge_forces(const std::vector<std::array<std::int32_t, 2>>& edges,
                                const std::vector<Vec3>& position, const std::vector<double>& radius,
                                BridgeSolver& solver, std::vector<Vec3>& force);

// Writes curve.csv text (header with units, one line per step).
std::string curve_csv(const std::vector<StepRecord>& steps);

}  // namespace drilos::core
