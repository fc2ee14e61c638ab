#pragma once
// The DEM step kernel shared by the contact law (contact_forces.cpp) and the step scheduler
// (step_loop.cpp): raw views of a step's arrays, the per-block partial sums, and the passes
// over the blocks of kBlock particles that the scheduler runs in order or in parallel.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/dem_internal.hpp"

namespace drilos::core::detail {

// Per-block partials in State::scratch_block (doubles, kStride per block):
// [w * 4 + 0..3] wall w force, stiffness, energy, count; then the slots below
constexpr std::size_t kStride = 32;
constexpr std::size_t kSlotBreaks = 24;     // bonds broken in the block's contacts
constexpr std::size_t kSlotMoved = 25;      // largest squared displacement since the rebuild [m²]
constexpr std::size_t kSlotBadForce = 26;   // lowest particle with a non-finite force, −1 none
constexpr std::size_t kSlotBadMotion = 27;  // lowest particle with runaway motion, −1 none
constexpr std::size_t kSlotMoved2 = 28;     // second largest (another particle) [m²]

struct ActiveWall {
  int index, axis;
  double inward;
};

// Raw views of everything a step touches (restrict: the arrays never overlap)
struct Kernel {
  const Model* model;
  std::size_t n, nb, nm;
  double dt;
  bool rebond;
  bool plastic;        // unbonded contacts plastic (unloading_stiffness_ratio > 1)
  double lambda_u;     // unloading stiffness ratio λ [-]
  double keep_plastic; // 1 − 1/λ [-]
  bool scalar_only;  // every contact through the scalar law (use_scalar_contact_law_only)
  // Packed particles: 4 doubles each, 32-byte aligned (x, y, z, R), (v, 0), (ω, 0)
  double* __restrict pk_x;
  double* __restrict pk_v;
  double* __restrict pk_w;
  // Particles
  Vec3* __restrict x;
  Vec3* __restrict v;
  Vec3* __restrict omega;
  Vec3* __restrict force;
  Vec3* __restrict torque;
  const Vec3* __restrict x_ref;
  const Vec3* __restrict external;
  const double* __restrict radius;
  const double* __restrict mass;
  const double* __restrict inv_mass;
  const double* __restrict inv_inertia;
  const std::int32_t* __restrict material;
  // Contacts
  const std::int32_t* __restrict offset;
  const std::int32_t* __restrict ci;
  const std::int32_t* __restrict cj;
  const std::int32_t* __restrict cbond;
  const std::int32_t* __restrict by_j_offset;
  const std::int32_t* __restrict by_j;
  std::uint8_t* __restrict flags;
  Vec3* __restrict shear;
  double* __restrict rest;
  double* __restrict plastic_pen;
  const double* __restrict kn;
  const double* __restrict ks;
  double* __restrict fn_out;
  Vec3* __restrict f_out;
  Vec3* __restrict tj_out;
  Vec3* __restrict ti_out;
  // Materials and bonds
  const double* tan_fric;
  const double* tan_res;
  const double* bond_fn_max;
  const double* bond_fs_coh;
  std::uint8_t* bond_broken;
  double* bond_rest;
  // Walls, body forces, integration
  const Wall* wall_state;
  ActiveWall walls[6];
  int n_walls;
  Vec3 g;
  bool has_gravity;
  Leapfrog lf;
  double max_ratio2;
  double skin;
  double* blk;
};

Kernel make_kernel(const Model& model, State& s);
inline std::size_t block_end(const Kernel& K, std::size_t b) { return std::min(K.n, (b + 1) * kBlock); }

// Passes over block b (contact_forces.cpp). A block's partial sums go to part =
// K.blk + b * kStride.
// Packed copies (x, R), v, ω of the block's particles.
void pack_block(const Kernel& K, std::size_t b);
// The contacts of the block's particles (pairs (i, j > i), i in the block), in contact order.
void contact_block(const Kernel& K, std::size_t b, double* part);
// Resultants of the block's particles (contacts, walls, external forces, gravity) and
// health check; with `advance`, the leapfrog step and the neighbour-list displacement test.
void particle_block(const Kernel& K, std::size_t b, double* part, bool advance);
// particle_block(..., advance = true), on the vector path where the build has one.
void advance_block(const Kernel& K, std::size_t b, double* part);
// Crack records of the bonds broken in the block's contacts of this step (positions of the
// step), appended to `out` unstamped; append_cracks stamps them with the state's time, step
// and stage and adds them to State::cracks.
void record_cracks_block(const Model& model, const Kernel& K, std::size_t b, std::vector<CrackRecord>& out);
void append_cracks(State& s, const CrackRecord* first, const CrackRecord* last);

// Reductions over the blocks, in block order.
std::int64_t lowest_flagged(const Kernel& K, std::size_t slot);  // −1: none
bool any_block(const Kernel& K, std::size_t slot);
bool list_outdated(const Kernel& K);  // the neighbour list needs a rebuild
bool step_failed(const Kernel& K);    // a non-finite resultant or a runaway motion
void sum_walls(State& s, const Kernel& K);
[[noreturn]] void force_fail(State& s, std::size_t p);

// The block ranges of the threads of a step (step_loop.cpp explains the phases): thread r
// owns blocks [s, e); [L, e) have pairs in later threads' blocks, [s, mid) are reached by
// earlier threads' pairs (all of them reach no further than `reached`, mid = min(reached, L)),
// threads [wait_from, r) are waited for.
struct BlockRange {
  std::size_t s = 0, mid = 0, L = 0, e = 0;
  std::size_t reached = 0;
  int wait_from = 0;
  bool operator==(const BlockRange&) const = default;
};
// The ranges steps() would use for the state's neighbour list (tests, benchmarks).
std::vector<BlockRange> block_ranges(const Model& model, State& s);

// Tests only: with true, every contact goes through the scalar law (the AVX2 path is
// skipped), so that the two paths can be compared bit for bit. Default false.
void use_scalar_contact_law_only(bool on);

}  // namespace drilos::core::detail
