// Stage 4 of a step: wall kinematics. Fixed walls stay, velocity walls move at their speed,
// stress-controlled walls follow a servo (as YADE's TriaxialStressController):
//   Δ = gain × (σ_target A − F) / Σ k_wall, capped at wall_max_speed_ratio × mean radius,
// moving inwards when the measured force F is below the target.
#include <algorithm>
#include <cmath>

#include "dem/dem_internal.hpp"

namespace drilos::core {

void apply_walls(const Model& model, State& s) {
  const double dt = s.dt_s;
  const double max_step = model.settings.wall_max_speed_ratio * model.mean_radius;
  for (int w = 0; w < 6; ++w) {
    Wall& wall = s.walls[static_cast<std::size_t>(w)];
    switch (wall.mode) {
      case WallMode::kOff:
      case WallMode::kFixed:
        break;
      case WallMode::kVelocity:
        wall.position_m += wall.velocity_m_s * dt;
        break;
      case WallMode::kStress: {
        // Area of the wall from the current positions of the walls across the other axes
        const int a = detail::wall_axis(w);
        double area = 1.0;
        for (int e = 0; e < 3; ++e) {
          if (e == a) continue;
          const Wall& lo = s.walls[static_cast<std::size_t>(2 * e)];
          const Wall& hi = s.walls[static_cast<std::size_t>(2 * e + 1)];
          const bool both = lo.mode != WallMode::kOff && hi.mode != WallMode::kOff;
          area *= both ? (hi.position_m - lo.position_m) : (model.box_hi[e] - model.box_lo[e]);
        }
        const double error = wall.target_stress_Pa * area - wall.force_N;  // [N]
        double step_in = wall.stiffness_N_m > 0.0 ? model.settings.wall_servo_gain * error / wall.stiffness_N_m
                                                  : (error > 0.0 ? max_step : 0.0);
        step_in = std::clamp(step_in, -max_step, max_step);
        const double dxw = detail::wall_inward(w) * step_in;
        wall.position_m += dxw;
        wall.velocity_m_s = dt > 0.0 ? dxw / dt : 0.0;
        break;
      }
    }
  }
}

}  // namespace drilos::core
