#pragma once
// Quasi-static drainage with trapping of both phases (seed paper §2.2, docs/physics.md §4): air at
// pressure 0 enters from a set of box faces (default the top, zmax; the sand-box sample also
// has its four sides in the air), water at −pc leaves through another set (default the
// bottom, zmin). At each capillary pressure pc, air invades every water
// pore connected through air to the air reservoir across a throat with pc > γ / r_entry and
// pc > γ / R_body(pore), repeated until stable; water clusters cut off from the water
// reservoir are then trapped for good, air clusters cut off from the air reservoir too.
//
// The invasion runs on an abstract graph (PoreGraph: volumes, body radii, throats with entry
// radii, reservoir flags) so that hand-built networks test it; graph_of() views a PoreNetwork.
// Reservoir pores: pores touching an air face are the air reservoir (air from the start);
// pores touching a water face and no air face are the water reservoir (always water). With
// several faces of a phase, all its reservoir pores form one reservoir: invasion starts from
// every air face, and a cluster is trapped only when it reaches none of its phase's faces.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "drilos/core/pore_network.hpp"

namespace drilos::core {

enum Phase : std::uint8_t { kAir = 0, kWater = 1 };

struct DrainageSettings {
  double surface_tension = 0.0728;  // γ [N/m] (water, 20 °C)
  // Capillary pressure steps [Pa], strictly increasing, all > 0 (default 50, 100, ..., 10000).
  std::vector<double> pc_steps = default_pc_steps();
  // Reservoir faces as face_bit() masks: air (non-wetting) and water (wetting), disjoint,
  // neither empty.
  std::uint8_t air_faces = face_bit(kFaceZmax);
  std::uint8_t water_faces = face_bit(kFaceZmin);
  // Count pores touching any box face in the saturation (YADE's default: no).
  bool boundary_pores_in_saturation = false;
  // Phase trapping (YADE's isPhaseTrapped, default true): a water cluster cut off from the
  // water reservoir through the pore network keeps the pressure of the moment it was cut
  // off and never drains; an air cluster cut off from the air reservoir is trapped. false:
  // both phases stay connected to their reservoirs whatever the network says (water through
  // the films and crevices along the grains, which the throat network does not resolve):
  // every water pore is at −pc and drains as soon as a neighbouring air pore admits it.
  bool trapping = true;

  // pc from `first` to `last` [Pa] in steps of `step` [Pa].
  static std::vector<double> default_pc_steps(double first = 50.0, double last = 10000.0,
                                              double step = 50.0);
};
// Throws drilos::Error naming the field: γ ≤ 0, face masks empty, out of range or sharing a
// face, pc list empty,
// non-positive or not strictly increasing.
void validate(const DrainageSettings& settings);

// The graph the invasion runs on (non-owning views, n_pores / n_throats entries).
struct PoreGraph {
  std::span<const double> pore_volume;               // [m³]
  std::span<const double> pore_radius;               // [m] body radius (≤ 0: never invaded)
  std::span<const std::uint8_t> pore_faces;          // face bitmask (reservoir membership)
  std::span<const std::array<std::int32_t, 2>> throat_pores;
  std::span<const double> throat_entry_radius;       // [m] (≤ 0: closed)
  std::span<const std::int32_t> pore_throat_offset;  // CSR, n_pores + 1
  std::span<const std::int32_t> pore_throat;
  std::int32_t n_pores() const { return static_cast<std::int32_t>(pore_volume.size()); }
};
PoreGraph graph_of(const PoreNetwork& network);

struct DrainageState {
  std::vector<std::uint8_t> phase;    // per pore: kWater or kAir
  // Per pore: 1 if the pore's phase cluster has lost its reservoir (trapped water or trapped
  // air, as `phase` says). Trapped water never drains; trapped air rejoins the reservoir air
  // if connected to it again (after a re-triangulation).
  std::vector<std::uint8_t> trapped;
  std::vector<double> trap_pc;        // [Pa] pc at which the pore's water was trapped (0 if not)
  std::vector<std::uint8_t> in_reservoir;  // per pore: connected through its phase to its reservoir
  double pc = 0.0;                    // [Pa] current capillary pressure
  // Scratch (sized once, reused; no allocation per step)
  std::vector<std::int32_t> stack;
};

// All water, air reservoir pores air; water connected to its reservoir.
DrainageState saturated_state(const PoreGraph& graph, const DrainageSettings& settings = {});
DrainageState saturated_state(const PoreNetwork& network, const DrainageSettings& settings = {});

struct InvasionReport {
  std::int64_t n_invaded = 0;            // pores turned water → air at this pc
  std::int64_t n_newly_trapped_water = 0;
  std::int64_t n_trapped_water = 0;      // all trapped water pores
  std::int64_t n_trapped_air = 0;
  bool breakthrough = false;             // air reaches a pore adjacent to the water reservoir
  double saturation = 0.0;               // after the step
};

// One capillary-pressure step (pc ≥ state.pc expected but not required). Throws on a graph /
// state size mismatch or pc < 0.
InvasionReport invade(const PoreGraph& graph, DrainageState& state, double pc,
                      const DrainageSettings& settings);
InvasionReport invade(const PoreNetwork& network, DrainageState& state, double pc,
                      const DrainageSettings& settings);

// Re-evaluates reservoir connectivity and trapping without invading (after a transfer).
void update_trapping(const PoreGraph& graph, DrainageState& state, const DrainageSettings& settings);

// Sw = Σ water pore volume / Σ pore volume over the counted pores [-].
double saturation(const PoreGraph& graph, const DrainageState& state, const DrainageSettings& settings);
double saturation(const PoreNetwork& network, const DrainageState& state,
                  const DrainageSettings& settings);

// Phase transfer after re-triangulation: each new pore takes the phase of the old pore that
// contains its centre (water if none). Returns the new phase array.
std::vector<std::uint8_t> transfer_phases(const PoreNetwork& old_net, const DrainageState& old_state,
                                          const PoreNetwork& new_net);
// Same, carrying the trapped flags and trap pressures too, then re-evaluating reservoirs
// and trapping on the new network at old_state.pc.
DrainageState transfer_state(const PoreNetwork& old_net, const DrainageState& old_state,
                             const PoreNetwork& new_net, const DrainageSettings& settings);

// Sub-resolution ("textural") pores inside the aggregates and the coating
// (docs/physics.md § 4, textural pores). A packing resolves each aggregate with a few dozen
// primaries, far coarser than the soil's: the throats between them are tens of µm where a
// real aggregate's (or a coating's) pores are µm and below and stay saturated over the
// experiment's suction range (the soil's textural, or plasma, porosity). With the model
// enabled, every throat whose three vertices are primaries of one aggregate (or all three
// coating grains) and every pore whose four vertices are, take the invasion radii of a
// geometrically similar packing of the real primaries: entry radius and body radius times
// d_textural / d_primary (the ratio capped at 1; scaling all lengths of a sphere packing
// scales its MS-P and inscribed radii alike). Only the invasion criteria change: geometry,
// forces and the throat observables keep the resolved sizes.
struct TexturalPores {
  bool enabled = false;
  // Diameters of the real primaries [m]; defaults: the paper's stated 0.052 mm (1 mm
  // aggregates), 0.030 mm (0.4 mm aggregates), 0.015 mm (coating).
  double coarse_diameter_m = 5.2e-5;
  double fine_diameter_m = 3.0e-5;
  double coating_diameter_m = 1.5e-5;
};
// Per particle: textural group (aggregate id, one group for all coating grains, -1 for
// loose grains) and radius ratio d_textural / d_particle, capped at 1.
struct TexturalGroups {
  std::vector<std::int32_t> group;
  std::vector<double> scale;
  bool empty() const { return group.empty(); }
};
// Empty when disabled. Throws drilos::Error on a diameter ≤ 0 or an aggregate class other
// than 0 / 1 (naming the aggregate).
TexturalGroups textural_groups(const Packing& packing, const TexturalPores& settings);
struct TexturalCount {
  std::int64_t pores = 0, throats = 0;  // scaled elements
};
// Scales throat_entry_radius and pore_radius of the elements inside one group (see
// TexturalPores) in place; the network must have its throat radii and pore sizes.
TexturalCount apply_textural_pores(PoreNetwork& network, const TexturalGroups& groups);

// Pore pressures of the state [Pa]: air 0, water −pc, trapped water −trap_pc.
void pore_pressures(const DrainageState& state, std::vector<double>& pressure_out);

// Total fluid force on every particle [N] (resized, overwritten): pressure integral over
// the sphere surfaces (pressure_forces) plus the meniscus forces on air–water throats
// (meniscus_forces, seed Eq. 2–6). Optional wall forces [N].
void fluid_forces(const PoreNetwork& network, const DrainageState& state,
                  std::vector<Vec3>& force_out, std::array<Vec3, 6>* wall_force_out = nullptr);

// Capillary pressure across each throat [Pa] (resized, overwritten): p_a − p_b of its pores
// where their phases differ (a meniscus), 0 elsewhere; `pressure` from pore_pressures().
void throat_pressures(const PoreNetwork& network, const DrainageState& state, const std::vector<double>& pressure,
                      std::vector<double>& pc_out);

// The forces of fluid_forces() kept per particle, so that after a move of some grains
// (move_pore_network on the same cells, with the same phases) only the particles of the
// recomputed pores and throats are summed again. Each particle's sum takes the same terms in
// the same order as fluid_forces() (pores ascending, then throats ascending), so the field
// equals a fresh fluid_forces() of the moved network bit for bit after any number of updates.
// An update costs O(changed pores) plus O(box-face pores) instead of O(network).
class FluidForceField {
 public:
  // Every force of the network and its phases (fluid_forces()).
  void assemble(const PoreNetwork& network, const DrainageState& state);
  // After `network` (the one assembled, its phases unchanged) moved by move_pore_network.
  // Throws drilos::Error when the network is not the assembled one (sizes).
  void update(const PoreNetwork& network, const PoreMoveChanges& changes);
  const std::vector<Vec3>& force() const { return force_; }        // [N] per particle
  const std::array<Vec3, 6>& wall_force() const { return wall_; }  // [N] per box face

 private:
  void index(const PoreNetwork& network);  // the incidences below, at the first update
  std::vector<double> pressure_, throat_pc_;  // [Pa] per pore, per throat (of assemble)
  // Per particle (CSR): its pore slots 4 p + s, p ascending; its throat slots 3 t + k, t ascending
  std::vector<std::int32_t> pore_offset_, pore_slot_, throat_offset_, throat_slot_;
  std::vector<std::int32_t> wall_pores_;      // pores with a box-face vertex, ascending
  std::vector<std::int32_t> stamp_, touched_;  // scratch of update
  std::int32_t epoch_ = 0;
  bool indexed_ = false;
  std::vector<Vec3> force_;
  std::array<Vec3, 6> wall_{};
};

}  // namespace drilos::core
