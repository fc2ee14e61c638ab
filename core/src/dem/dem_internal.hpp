#pragma once
// Internals shared by the DEM stages: thread count, fixed-size reduction blocks (so that
// sums do not depend on the thread count), wall geometry, contact stiffness, health errors.
#include <omp.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <string>

#include "drilos/core/dem.hpp"

namespace drilos::core::detail {

// Particles per reduction block: partial sums are formed per block in index order, then
// summed over blocks in order, whatever the number of threads.
inline constexpr std::size_t kBlock = 256;

inline std::size_t n_blocks(std::size_t n) { return (n + kBlock - 1) / kBlock; }

// Threads of the parallel loops: the setting, or (0 = auto) all of them but no more than one
// per ~640 particles: below, the synchronisation of a step costs about what a second thread
// saves (measured with the former two-barrier schedule, bench_dem, 5000 steps, 2 threads,
// default libgomp wait policy: 500 spheres 1.04x, 1000 1.21x, 2000 1.42x). Results do not
// depend on it.
inline int thread_count(const Model& model) {
  if (model.settings.n_threads > 0) return model.settings.n_threads;
  const int by_size = static_cast<int>(model.n_particles / 640) + 1;
  return by_size < omp_get_max_threads() ? by_size : omp_get_max_threads();
}

// Internal contact flags beyond the public ones (cleared by the crack pass).
inline constexpr std::uint8_t kJustBrokeTensile = 8;
inline constexpr std::uint8_t kJustBrokeShear = 16;

// Wall w: axis w / 2; inward normal +axis for even w (min walls), −axis for odd w.
inline int wall_axis(int w) { return w / 2; }
inline double wall_inward(int w) { return (w % 2 == 0) ? 1.0 : -1.0; }

// Normal stiffness of two spheres, kn = 2 E1 R1 E2 R2 / (E1 R1 + E2 R2) (docs/physics.md §2).
inline double pair_stiffness(double e1r1, double e2r2) {
  return (e1r1 + e2r2) > 0.0 ? 2.0 * e1r1 * e2r2 / (e1r1 + e2r2) : 0.0;
}

// Normal stiffness of particle p against a wall (the wall a sphere of the same radius,
// Young's modulus wall_young_Pa or, when 0, that of the particle: kn = E R).
// Normal stiffness of contact k on its unloading line [N/m]: kn for an intact bond, λ kn for
// an unbonded contact (λ = unloading_stiffness_ratio, 1 = elastic); what the time step and
// the recoverable energy see.
inline double unloading_normal_stiffness(const Model& model, const Contacts& c, std::size_t k) {
  return (c.flags[k] & kBonded) ? c.kn[k] : model.settings.unloading_stiffness_ratio * c.kn[k];
}

inline double wall_stiffness(const Model& model, std::size_t p) {
  const double e = model.materials[static_cast<std::size_t>(model.material[p])].young_Pa;
  const double ew = model.settings.wall_young_Pa > 0.0 ? model.settings.wall_young_Pa : e;
  const double r = model.radius[p];
  return pair_stiffness(e * r, ew * r);
}

// Throws the numerical-health error: "dem: step S, stage X: particle P: what".
[[noreturn]] void health_fail(const State& state, const char* stage, std::int64_t particle,
                              const std::string& what);

// Leapfrog step of one particle with Cundall's local damping (integrate.cpp documents the
// scheme): a = F / m, a_k ← a_k (1 − λ sign(a_k (v_k + a_k dt / 2))), v += a dt, x += v dt,
// the same for ω with T / I. Returns false on runaway motion (|dx|² > max_dx2 [m²]) or a
// non-finite ω.
struct Leapfrog {
  double dt, half_dt, lambda;
};
inline double damp_sign(double a) { return a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : 0.0); }
inline Vec3 cundall_damp(Vec3 a, const Vec3& v, double lambda, double half_dt) {
  for (int k = 0; k < 3; ++k) a[k] *= 1.0 - lambda * damp_sign(a[k] * (v[k] + half_dt * a[k]));
  return a;
}
inline bool leapfrog_particle(const Leapfrog& lf, const Vec3& f, const Vec3& t, double inv_m, double inv_i,
                              double max_dx2, Vec3& x, Vec3& v, Vec3& w) {
  // Translation
  Vec3 a = f * inv_m;
  if (lf.lambda > 0.0) a = cundall_damp(a, v, lf.lambda, lf.half_dt);
  const Vec3 vp = v + lf.dt * a;
  const Vec3 dx = lf.dt * vp;
  // Rotation (spheres: no orientation needed)
  Vec3 alpha = t * inv_i;
  if (lf.lambda > 0.0) alpha = cundall_damp(alpha, w, lf.lambda, lf.half_dt);
  const Vec3 wp = w + lf.dt * alpha;
  v = vp;
  w = wp;
  x += dx;
  // Health: finite, and no jump of more than a fraction of the radius in one step
  return dx.squaredNorm() <= max_dx2 && std::isfinite(wp.squaredNorm());
}

// The integrate() health error for particle p (after its update).
[[noreturn]] void integrate_fail(const Model& model, const State& s, std::size_t p);

// steps(): n steps with one OpenMP parallel region between neighbour rebuilds
// (step_loop.cpp).
void run_steps(const Model& model, State& state, std::int64_t n);

// Derived per-contact arrays (kn, ks, CSR by i and by j) from contacts.i / j / bond.
void finish_contacts(const Model& model, Contacts& c);

// Sizes every per-particle buffer of a state for the model.

// The two largest squared displacements since the last neighbour rebuild (of two different
// particles). The list holds every pair closer than R_i + R_j + skin at the rebuild, and a
// pair's gap closes by at most the sum of its two displacements: the list stays valid while
// the two largest displacements add up to no more than the skin. (A single rattler may so
// travel a whole skin; when every particle moves alike this is the usual skin / 2 rule.)
struct LargestTwo {
  double d1 = 0.0, d2 = 0.0;  // [m²] d1 ≥ d2
  void add(double e2) {
    if (!(e2 > d2)) return;  // (NaN: the motion check reports it)
    if (e2 > d1) d2 = d1, d1 = e2;
    else d2 = e2;
  }
  bool outdated(double skin) const { return std::sqrt(d1) + std::sqrt(d2) > skin; }
};
void size_buffers(const Model& model, State& state);

}  // namespace drilos::core::detail

namespace drilos::core::detail {

// Cell list over the current positions with cells of edge ≥ min_cell_m (made larger when
// the bounding box would need more than ~4 cells per particle). Serial counting sort:
// particles appear in ascending id within each cell.
void build_grid(const std::vector<Vec3>& position, double min_cell_m, CellGrid& grid);

inline int grid_coord(const CellGrid& g, double x, double lo, int dim) {
  const int c = static_cast<int>((x - lo) / g.cell_m);
  return c < 0 ? 0 : (c >= dim ? dim - 1 : c);
}

// Calls run(k0, k1) for the ranges [k0, k1) of g.particles that make up the 27 cells around x
// (nine ranges: the three cells of a row are contiguous in the CSR).
template <class F>
inline void for_each_near_range(const CellGrid& g, const Vec3& x, F&& run) {
  const int cx = grid_coord(g, x.x(), g.lo.x(), g.dims[0]);
  const int cy = grid_coord(g, x.y(), g.lo.y(), g.dims[1]);
  const int cz = grid_coord(g, x.z(), g.lo.z(), g.dims[2]);
  for (int z = (cz > 0 ? cz - 1 : 0); z <= (cz + 1 < g.dims[2] ? cz + 1 : cz); ++z)
    for (int y = (cy > 0 ? cy - 1 : 0); y <= (cy + 1 < g.dims[1] ? cy + 1 : cy); ++y) {
      const int row = (z * g.dims[1] + y) * g.dims[0];
      const int x0 = row + (cx > 0 ? cx - 1 : 0);
      const int x1 = row + (cx + 1 < g.dims[0] ? cx + 1 : cx);
      run(g.cell_start[static_cast<std::size_t>(x0)], g.cell_start[static_cast<std::size_t>(x1) + 1]);
    }
}

// Calls f(j) for every particle j in the 27 cells around x.
template <class F>
inline void for_each_near(const CellGrid& g, const Vec3& x, F&& f) {
  for_each_near_range(g, x, [&](std::int32_t k0, std::int32_t k1) {
    for (std::int32_t k = k0; k < k1; ++k) f(g.particles[static_cast<std::size_t>(k)]);
  });
}

// The number of particles in those cells (x's own included): an upper bound of its near
// pairs that reads no position.
inline std::int32_t count_near(const CellGrid& g, const Vec3& x) {
  std::int32_t count = 0;
  for_each_near_range(g, x, [&](std::int32_t k0, std::int32_t k1) { count += k1 - k0; });
  return count;
}

}  // namespace drilos::core::detail
