// Stage 3 of a step: leapfrog integration with Cundall's local non-viscous damping.
//
//   a = F / m, each component damped: a_k ← a_k (1 − λ sign(a_k v_k(t)))   (Cundall 1987;
//   v_k(t) ≈ v_k(t − dt/2) + a_k dt / 2, as YADE's NewtonIntegrator)
//   v(t + dt/2) = v(t − dt/2) + a dt,   x(t + dt) = x(t) + v(t + dt/2) dt
// and the same for the angular velocity of the spheres with the torque and I = 2/5 m R².
// The per-particle update (detail::leapfrog_particle) is shared with the fused step loop.
#include <algorithm>
#include <cmath>

#include "dem/dem_internal.hpp"

namespace drilos::core {
namespace detail {

void integrate_fail(const Model& model, const State& s, std::size_t p) {
  const double dt = s.dt_s;
  health_fail(s, "integrate", static_cast<std::int64_t>(p),
              "moved " + std::to_string((s.velocity[p] * dt).norm()) + " m in one step (radius " +
                  std::to_string(model.radius[p]) + " m, speed " + std::to_string(s.velocity[p].norm()) +
                  " m/s): non-finite or exploding motion; time step too large?");
}

}  // namespace detail

void integrate(const Model& model, State& s) {
  using namespace detail;
  const std::size_t n = model.n_particles;
  const double dt = s.dt_s;
  const Leapfrog lf{dt, 0.5 * dt, model.settings.local_damping};
  const double max_ratio2 = model.settings.max_step_displacement_ratio * model.settings.max_step_displacement_ratio;
  Vec3* x = s.position.data();
  Vec3* v = s.velocity.data();
  Vec3* w = s.angular_velocity.data();
  const Vec3* f = s.force.data();
  const Vec3* t = s.torque.data();
  const double* inv_m = model.inv_mass.data();
  const double* inv_i = model.inv_inertia.data();
  const double* radius = model.radius.data();
  std::int64_t bad = INT64_MAX;  // lowest particle that misbehaved
#pragma omp parallel for num_threads(thread_count(model)) schedule(static) reduction(min : bad)
  for (std::size_t p = 0; p < n; ++p) {
    const double r = radius[p];
    if (!leapfrog_particle(lf, f[p], t[p], inv_m[p], inv_i[p], max_ratio2 * r * r, x[p], v[p], w[p]))
      bad = std::min(bad, static_cast<std::int64_t>(p));
  }
  if (bad != INT64_MAX) integrate_fail(model, s, static_cast<std::size_t>(bad));
}

}  // namespace drilos::core
