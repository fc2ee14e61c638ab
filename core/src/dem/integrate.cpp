// Stage 3 of a step: leapfrog integration with Cundall's local non-viscous damping.
//
//   a = F / m, each component damped: a_k ← a_k (1 − λ sign(a_k v_k(t)))   (Cundall 1987;
//   v_k(t) ≈ v_k(t − dt/2) + a_k dt / 2, as YADE's NewtonIntegrator)
//   v(t + dt/2) = v(t − dt/2) + a dt,   x(t + dt) = x(t) + v(t + dt/2) dt
// and the same for the angular velocity of the spheres with the torque and I = 2/5 m R².
#include <algorithm>
#include <cmath>

#include "dem/dem_internal.hpp"

namespace drilos::core {
namespace {

inline double sign(double a) { return a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : 0.0); }

// Cundall local damping of one acceleration vector.
inline Vec3 damp(Vec3 a, const Vec3& v, double lambda, double half_dt) {
  for (int k = 0; k < 3; ++k) a[k] *= 1.0 - lambda * sign(a[k] * (v[k] + half_dt * a[k]));
  return a;
}

}  // namespace

void integrate(const Model& model, State& s) {
  using namespace detail;
  const std::size_t n = model.n_particles;
  const std::size_t nb = n_blocks(n);
  const double dt = s.dt_s, half_dt = 0.5 * dt;
  const double lambda = model.settings.local_damping;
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
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t p_end = std::min(n, (b + 1) * kBlock);
    for (std::size_t p = b * kBlock; p < p_end; ++p) {
      // Translation
      Vec3 a = f[p] * inv_m[p];
      if (lambda > 0.0) a = damp(a, v[p], lambda, half_dt);
      const Vec3 vp = v[p] + dt * a;
      const Vec3 dx = dt * vp;
      // Rotation (spheres: no orientation needed)
      Vec3 alpha = t[p] * inv_i[p];
      if (lambda > 0.0) alpha = damp(alpha, w[p], lambda, half_dt);
      const Vec3 wp = w[p] + dt * alpha;
      v[p] = vp;
      w[p] = wp;
      x[p] += dx;
      // Health: finite, and no jump of more than a fraction of the radius in one step
      const double r = radius[p];
      const double dx2 = dx.squaredNorm();
      if (!(dx2 <= max_ratio2 * r * r) || !std::isfinite(wp.squaredNorm())) bad = std::min(bad, static_cast<std::int64_t>(p));
    }
  }
  if (bad != INT64_MAX) {
    const auto p = static_cast<std::size_t>(bad);
    health_fail(s, "integrate", bad,
                "moved " + std::to_string((s.velocity[p] * dt).norm()) + " m in one step (radius " +
                    std::to_string(radius[p]) + " m, speed " + std::to_string(s.velocity[p].norm()) +
                    " m/s): non-finite or exploding motion; time step too large?");
  }
}

}  // namespace drilos::core
