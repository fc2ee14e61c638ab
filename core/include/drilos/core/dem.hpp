#pragma once
// The discrete element engine: soft spheres, linear cohesive-frictional contact law
// (JCFpm, Scholtès & Donzé 2012), Cundall local damping, leapfrog integration, six planar
// walls. docs/physics.md §2.
//
//   Model model = make_model(packing, {matrix_params, coating_params}, settings);
//   State state = make_state(model, packing);
//   state.external_force = fluid_forces;          // [N], held during equilibration
//   EquilibriumReport r = equilibrate(model, state, {});
//
// A constant Model (what the system is) and an evolving State (what it is doing), as in
// MuJoCo: every function takes (const Model&, State&). Particle quantities are structures
// of arrays indexed by particle id; contacts live in a flat array sorted by (i, j).
// Results depend only on the input and never on the thread count (no atomics: per-contact
// forces are gathered per particle in a fixed order).
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products on Vec3

#include "drilos/base/error.hpp"
#include "drilos/base/h5.hpp"
#include "drilos/core/packing_data.hpp"

namespace drilos {
class Rng;
}

namespace drilos::core {

// ---------------------------------------------------------------------------------------
// Settings
// ---------------------------------------------------------------------------------------

// Micro parameters of one material (index = material id of the packing: kMatrix, kCoating).
struct MaterialParams {
  double young_Pa = 6.7e6;                     // particle stiffness E [Pa]; kn = 2E1R1E2R2/(E1R1+E2R2)
  double stiffness_ratio = 0.3;                // α = ks/kn [-]
  double bond_strength_Pa = 870.0;             // nominal (mean) tensile bond strength σt [Pa]
  std::optional<double> cohesion_Pa;           // bond cohesion c [Pa]; default = σt
  double friction_deg = 30.0;                  // contact friction angle φ [deg]
  std::optional<double> residual_friction_deg; // friction of broken bonds [deg]; default = φ
  double density_kg_m3 = 2640.0;               // particle density ρ [kg m^-3]
  double weibull_shape = 1.5;                  // Weibull shape k of bond strengths [-]
  bool cohesive = true;                        // bonds of this material carry cohesion
};

// Numerical settings of the engine. Defaults are the paper's (docs/physics.md §2).
struct DemSettings {
  double local_damping = 0.1;     // Cundall local damping coefficient λ [-], 0 = undamped
  double dt_safety = 0.8;         // time step = dt_safety × critical step, in (0, 1] [-]
  double fixed_dt_s = 0.0;        // > 0: use this time step [s] instead of the critical one
  double verlet_skin_ratio = 0.2; // Verlet skin = ratio × mean radius [-]; neighbour lists are
                                  // rebuilt when the two largest particle displacements
                                  // since the last rebuild add up to more than the skin
  double bond_detection_gap_ratio = 0.0;  // find_bond_pairs(): a pair is bondable when its
                                          // gap ≤ ratio × min(R1, R2) [-]
  bool rebond = false;            // a broken bond re-forms (with its strength) on re-contact
  // Plastic unbonded contacts (Walton & Braun 1986; a departure from JCFpm, off at 1): a
  // contact without an intact bond loads along Fn = kn D and unloads along the stiffer
  // λ kn (D − Dp), Dp = Dmax (1 − 1/λ) the plastic penetration left by the largest D reached,
  // so that only 1/λ of the loading overlap is recovered; Fn ≥ 0. λ = this ratio [-], ≥ 1;
  // 1 = the elastic JCFpm law, bit for bit. docs/physics.md §2.
  double unloading_stiffness_ratio = 1.0;
  Vec3 gravity_m_s2 = Vec3::Zero();  // gravitational acceleration [m s^-2]
  double density_scaling = 1.0;   // masses and inertias multiplied by this (quasi-static
                                  // runs; report it) [-]
  // Per-particle density scaling for quasi-static runs (YADE's NewtonIntegrator /
  // GlobalStiffnessTimeStepper densityScaling): a particle whose own critical step
  // √(m / (E R)) is shorter than the shortest of the matrix's particles (material 0) is made
  // heavier, mass and inertia × (that step / its step)², so a stiff coating no longer sets
  // the time step of a soft matrix. Weights keep the true masses; equilibria are unchanged,
  // only the fictitious dynamics that reach them. A packing of matrix alone is unaffected.
  bool match_matrix_time_step = false;
  int n_threads = 0;              // OpenMP threads; 0 = auto: all, at most one per 640 particles
  double wall_young_Pa = 0.0;     // wall stiffness E_w [Pa] in kn = 2 E R E_w R/(E R + E_w R);
                                  // 0 = that of the particle (kn = E R)
  double wall_servo_gain = 0.25;  // stress-controlled walls: displacement per step =
                                  // gain × (F_target − F) / Σ k_wall [-]
  double wall_max_speed_ratio = 1e-3;  // cap of a servo wall's displacement per step, as a
                                       // fraction of the mean radius [-]
  double max_step_displacement_ratio = 0.5;  // health check: a particle moving more than this
                                             // × its radius in one step is an error [-]
};

// ---------------------------------------------------------------------------------------
// Model: constant after make_model()
// ---------------------------------------------------------------------------------------

struct Model {
  std::size_t n_particles = 0;
  // Particles (n_particles each)
  std::vector<double> radius;         // [m]
  std::vector<double> mass;           // [kg] (density scaling included)
  std::vector<double> weight_mass;    // [kg] true mass ρ 4/3 π R³ (gravity)
  std::vector<double> inv_mass;       // [kg^-1]
  std::vector<double> inertia;        // [kg m^2] 2/5 m R^2
  std::vector<double> inv_inertia;    // [kg^-1 m^-2]
  std::vector<std::int32_t> material; // index into materials
  std::vector<std::int32_t> aggregate;  // aggregate id, -1 none
  // Bonds (n_bonds each), sorted by (i, j), i < j; CSR by i in bond_offset (n_particles + 1)
  std::vector<std::int32_t> bond_i, bond_j;
  std::vector<double> bond_area;           // A = π min(R1, R2)^2 [m^2]
  std::vector<double> bond_tensile_force;  // Fn,max = factor × σt × A [N]
  std::vector<double> bond_cohesion_force; // factor × c × A [N]
  std::vector<double> bond_rest_penetration;  // initial penetration R1 + R2 − d0 [m]
  std::vector<std::int32_t> bond_offset;
  // Materials and derived constants
  std::vector<MaterialParams> materials;
  std::vector<double> tan_friction;        // per material: tan φ [-]
  std::vector<double> tan_residual;        // per material: tan φ_residual [-]
  // Per material pair (a × n_materials + b): tan(min(φa, φb)) and its residual value [-]
  std::vector<double> pair_tan_friction, pair_tan_residual;
  DemSettings settings;
  double mean_radius = 0.0;  // [m]
  double min_radius = 0.0;   // [m]
  double max_radius = 0.0;   // [m]
  double verlet_skin = 0.0;  // [m]
  Vec3 box_lo = Vec3::Zero(), box_hi = Vec3::Zero();  // packing box [m]

  std::size_t n_bonds() const { return bond_i.size(); }
};

// Builds and validates a model (negative or non-finite radius, NaN position, a material id
// without parameters, a bond naming a missing particle or itself, bad settings →
// drilos::Error naming the item). `materials[m]` are the parameters of material id m.
Model make_model(const Packing& packing, std::vector<MaterialParams> materials,
                 const DemSettings& settings = {});

// ---------------------------------------------------------------------------------------
// State: evolves with step()
// ---------------------------------------------------------------------------------------

// Six planar frictionless walls, YADE order: xmin, xmax, ymin, ymax, zmin, zmax.
// Wall w is normal to axis w / 2; a min wall (w even) pushes particles towards +axis.
enum class WallMode : std::uint8_t {
  kOff = 0,       // no wall
  kFixed = 1,     // immobile
  kVelocity = 2,  // moves at `velocity_m_s`
  kStress = 3,    // servo-controlled to `target_stress_Pa`
};

struct Wall {
  WallMode mode = WallMode::kOff;
  double position_m = 0.0;       // plane coordinate along its axis [m]
  double velocity_m_s = 0.0;     // along +axis [m s^-1] (written by the servo in kStress)
  double target_stress_Pa = 0.0; // kStress: compressive normal stress to reach [Pa]
  // Written by contact_forces() each step:
  double force_N = 0.0;          // compressive normal force of the particles on it [N] (≥ 0)
  double stiffness_N_m = 0.0;    // Σ normal stiffness of its contacts [N m^-1]
  int n_contacts = 0;
  double elastic_energy_J = 0.0;  // Σ ½ k pen² of its contacts [J]
};

enum class CrackMode : std::uint8_t { kTensile = 0, kShear = 1 };

// One broken bond (docs/physics.md §2 "record every break").
struct CrackRecord {
  double time_s = 0.0;
  std::int64_t step = 0;
  std::int32_t stage = 0;          // State::stage when it broke (pressure-step index)
  Vec3 point = Vec3::Zero();       // contact point [m]
  Vec3 normal = Vec3::Zero();      // unit contact normal, i → j (crack-plane normal)
  CrackMode mode = CrackMode::kTensile;
  double area_m2 = 0.0;            // bond cross-section A (crack surface) [m^2]
  std::int32_t material = 0;       // material of particle i
  std::int32_t aggregate = -1;     // aggregate of particle i
  std::int32_t i = 0, j = 0;       // particle pair, i < j
  std::int32_t bond = 0;           // bond index in the model
};

// Contact flags (Contacts::flags).
enum ContactFlag : std::uint8_t {
  kTouching = 1,     // in contact (force-carrying) after the last contact_forces()
  kBonded = 2,       // carries an intact bond
  kBrokenBond = 4,   // a bond that broke and whose spheres have not yet separated
};

// Neighbour pairs (potential contacts), a flat array sorted by (i, j), i < j, with a CSR
// index by i (`offset`, n_particles + 1) and its transpose by j (`by_j_offset`,
// `by_j_contact`). Rebuilt by update_neighbours(), history carried over by (i, j).
struct Contacts {
  std::vector<std::int32_t> i, j;
  std::vector<std::int32_t> bond;           // bond index, -1 none
  std::vector<std::uint8_t> flags;          // ContactFlag bits
  std::vector<Vec3> shear_force;            // [N] on j by i, in the contact plane (history)
  std::vector<double> rest_penetration;     // [m] D = penetration − rest (bonds), else 0
  std::vector<double> plastic_penetration;  // [m] Dp of a plastic unbonded contact, else 0
  // Derived at rebuild from the model (not saved):
  std::vector<double> kn, ks;               // [N m^-1]
  // Written by contact_forces():
  std::vector<double> normal_force;         // [N] signed, compression > 0
  std::vector<Vec3> force;                  // [N] total force on j by i
  std::vector<Vec3> torque_j;               // [N m] torque on j
  std::vector<Vec3> torque_i;               // [N m] torque on i (scratch of the particle sums)
  std::vector<std::int32_t> offset, by_j_offset, by_j_contact;

  std::size_t size() const { return i.size(); }
};

// Cell list of the neighbour search (scratch, rebuilt with the neighbour list).
struct CellGrid {
  Vec3 lo = Vec3::Zero();             // [m] lower corner
  double cell_m = 0.0;                // [m] cell edge
  std::array<int, 3> dims{1, 1, 1};   // cells per axis
  std::vector<std::int32_t> cell_start;  // (n_cells + 1) CSR into `particles`
  std::vector<std::int32_t> particles;   // particle ids by cell, ascending within a cell
  std::vector<std::int32_t> particle_cell;  // cell of each particle
};

struct State {
  // Kinematics (n_particles each), written by integrate()
  std::vector<Vec3> position;          // [m]
  std::vector<Vec3> velocity;          // [m s^-1] at t − dt/2 (leapfrog)
  std::vector<Vec3> angular_velocity;  // [rad s^-1] at t − dt/2
  // Resultants (n_particles each), written by contact_forces(): contacts + walls +
  // external + gravity, before damping
  std::vector<Vec3> force;             // [N]
  std::vector<Vec3> torque;            // [N m]
  // Set by the caller (fluid coupling), held constant by step()
  std::vector<Vec3> external_force;    // [N] (n_particles)
  // Bonds (n_bonds each)
  std::vector<std::uint8_t> bond_broken;       // 1 once broken
  std::vector<double> bond_rest_penetration;   // [m] rest state (reset on re-bonding)
  // Contacts and neighbour bookkeeping
  Contacts contacts;
  std::vector<Vec3> reference_position;  // [m] positions at the last neighbour rebuild
  bool neighbours_valid = false;  // set false after moving particles by hand: forces a rebuild
  // Boundaries
  std::array<Wall, 6> walls;
  // Clock
  double time_s = 0.0;
  std::int64_t step = 0;
  double dt_s = 0.0;                   // current time step [s]
  std::int32_t stage = 0;              // label written into each crack (pressure step)
  // Every bond break, in order
  std::vector<CrackRecord> cracks;
  // Counters
  std::int64_t n_neighbour_rebuilds = 0;
  // Scratch buffers (sized by make_state, never saved)
  std::vector<double> scratch_block;   // per-block partial reductions
  std::vector<std::int32_t> scratch_int;
  std::vector<double> scratch_pack;    // particles packed for the contact kernel, 32-byte
                                       // records: (x, y, z, R), then (v, 0), then (ω, 0) blocks
  std::vector<std::int32_t> scratch_by_j;  // contacts.by_j_contact with the pairs that cross
                                           // between threads sent to their mailbox slots
  Contacts contacts_back;              // the previous list during a rebuild
  CellGrid grid;
  std::vector<double> thread_speed;    // measured speed of each DEM thread (work per second,
                                       // relative): sizes their block ranges; never changes
                                       // a result
};

// A state at rest at the packing positions: walls at the box faces, bottom (zmin) and the
// four laterals fixed, top (zmax) off; dt from critical_time_step().
State make_state(const Model& model, const Packing& packing);

// ---------------------------------------------------------------------------------------
// Stepping (one file per stage in core/src/dem/)
// ---------------------------------------------------------------------------------------

// The error of a step that failed its numerical health check (a non-finite force or a
// runaway motion): a drilos::Error a caller may answer with a smaller time step.
class DemHealthError : public Error {
 public:
  using Error::Error;
};

// One time step: update_neighbours → contact_forces → integrate → apply_walls.
// Throws DemHealthError (naming the step, stage and particle) on NaN or runaway motion.
void step(const Model& model, State& state);
void steps(const Model& model, State& state, std::int64_t n);

// The stages, exposed for tests and tools.
void update_neighbours(const Model& model, State& state, bool force_rebuild = false);
void contact_forces(const Model& model, State& state);  // includes external + gravity
void integrate(const Model& model, State& state);
void apply_walls(const Model& model, State& state);

struct EquilibriumSettings {
  double tolerance = 0.01;             // unbalanced-force ratio to reach [-]
  std::int64_t check_interval = 100;   // steps between checks
  std::int64_t max_steps = 1'000'000;  // step cap
  std::int64_t min_steps = 0;          // steps always taken first
};

struct EquilibriumReport {
  std::int64_t steps = 0;    // steps taken
  double ratio = 0.0;        // unbalanced-force ratio at the end [-]
  bool converged = false;    // false: hit max_steps
};

// Steps until unbalanced_force_ratio() < tolerance (checked every check_interval steps).
EquilibriumReport equilibrate(const Model& model, State& state,
                              const EquilibriumSettings& settings = {});

// ---------------------------------------------------------------------------------------
// Diagnostics
// ---------------------------------------------------------------------------------------

// Critical time step [s]: min over particles of √(m / K), K the largest diagonal term of the
// summed translational contact stiffness (and √(I / K_rot) for rotations); a particle
// without contacts uses the stiffness of a contact with an identical sphere (kn = E R).
// Without the dt_safety factor.
double critical_time_step(const Model& model, const State& state);

// Mean |resultant force| over particles / mean |contact force| over force-carrying contacts
// (walls included) [-]; 0 when nothing touches. Uses state.force from the last step.
double unbalanced_force_ratio(const Model& model, const State& state);

// Largest |resultant force| of one particle / mean |contact force| (as above) [-]: sees the
// few grains that are not in equilibrium (a grain knocked loose and driven by a fluid force)
// that the mean hides. 0 when nothing touches and nothing is loaded.
double max_unbalanced_force_ratio(const Model& model, const State& state);

struct Energies {
  // At the last force evaluation t; kinetic terms as ½ m v(t − dt/2)·v(t + dt/2), the
  // leapfrog energy (exactly conserved for linear forces, undamped)
  double kinetic_translational = 0.0;  // Σ ½ m v² [J]
  double kinetic_rotational = 0.0;     // Σ ½ I ω² [J]
  double elastic_normal = 0.0;         // Σ ½ kn D² over touching contacts and walls [J]
  double elastic_shear = 0.0;          // Σ ½ |Fs|² / ks [J]
  double total() const {
    return kinetic_translational + kinetic_rotational + elastic_normal + elastic_shear;
  }
};
Energies energies(const Model& model, const State& state);

// FNV-1a of positions, velocities, angular velocities, contact history, bond flags, walls,
// clock and cracks.
std::uint64_t state_hash(const State& state);

// Number of bonds still intact.
std::size_t n_intact_bonds(const State& state);

// A rattler: particle p has no intact bond and fewer than four touching contacts (particles
// and walls together) at the last force evaluation, so it carries none of the packing's load
// (a sphere is held in 3D by at least d + 1 = 4 contacts): a grain freed of its bonds and
// knocked about its pore. False without a neighbour list.
bool is_rattler(const Model& model, const State& state, std::size_t p);

// ---------------------------------------------------------------------------------------
// Bonds and strengths
// ---------------------------------------------------------------------------------------

// Weibull factor of one bond: X / Γ(1 + 1/k), X ~ Weibull(k, 1), so that the mean strength
// is the nominal one (Barbosa et al. 2022b).
double weibull_strength_factor(Rng& rng, double shape);

// Pairs that should be bonded: same aggregate (≥ 0), or both of the coating material, with
// gap ≤ gap_ratio × min(R1, R2); each gets a Weibull factor drawn from
// derive_seed(seed, bond index) with the given shape. Sorted by (i, j).
std::vector<PackingBond> find_bond_pairs(const Packing& packing, double gap_ratio,
                                         std::uint64_t seed, double weibull_shape = 1.5);

// ---------------------------------------------------------------------------------------
// Persistence: save → load → continue reproduces an uninterrupted run bit for bit
// ---------------------------------------------------------------------------------------

// Writes the state into group `group` of a new HDF5 file (replaced atomically).
void save_state(const State& state, const std::filesystem::path& path,
                const std::string& group = "dem_state");
// Reads a state saved by save_state for this model (sizes checked → drilos::Error).
State load_state(const Model& model, const std::filesystem::path& path,
                 const std::string& group = "dem_state");
// The same, into / from an open file (e.g. a simulation checkpoint holding other groups).
void save_state(const State& state, h5::File& file, const std::string& group);
State load_state(const Model& model, const h5::File& file, const std::string& group);

}  // namespace drilos::core
