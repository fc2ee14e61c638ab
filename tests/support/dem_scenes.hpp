#pragma once
// Scene builders shared by the DEM tests and the DEM benchmark (tests/bench/bench_dem.cpp).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "drilos/base/random.hpp"
#include "drilos/core/dem.hpp"
#include "drilos/core/packing_data.hpp"

namespace drilos::test {

// A bonded polydisperse packing: spheres on a jittered face-centred cubic lattice (12
// neighbours each at distance 2r), radii uniform in [r (1 − polydispersity), r], centres
// shifted by up to jitter × r per axis, particle order shuffled or not. Pairs closer than
// gap_ratio × min(R) are bonded (find_bond_pairs, Weibull factors from the seed): with the
// defaults about 9 bonds per sphere (6–12). Deterministic by seed.
struct BondedPackingSpec {
  std::size_t n_particles = 10000;
  double radius_m = 26e-6;          // r [m] (the paper's coarse primaries: 52 µm diameter)
  double polydispersity = 0.1;      // [-]
  double jitter = 0.02;             // [-]
  double gap_ratio = 0.15;          // [-]
  double weibull_shape = 1.5;       // [-]
  bool shuffle = false;             // random particle order (worst case for caches)
  std::uint64_t seed = 1;
};

inline core::Packing bonded_lattice_packing(const BondedPackingSpec& spec) {
  core::Packing p;
  Rng rng(spec.seed);
  const double a = 2.0 * spec.radius_m;                  // nearest-neighbour distance
  const double cell = a * std::sqrt(2.0);                // FCC cube edge
  const auto m = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(spec.n_particles) / 4.0)));
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (std::size_t z = 0; z < m && p.radius.size() < spec.n_particles; ++z)
    for (std::size_t y = 0; y < m && p.radius.size() < spec.n_particles; ++y)
      for (std::size_t x = 0; x < m && p.radius.size() < spec.n_particles; ++x)
        for (const auto& bsite : basis) {
          if (p.radius.size() >= spec.n_particles) break;
          core::Vec3 c((static_cast<double>(x) + bsite[0]) * cell, (static_cast<double>(y) + bsite[1]) * cell,
                       (static_cast<double>(z) + bsite[2]) * cell);
          for (int k = 0; k < 3; ++k) c[k] += spec.jitter * spec.radius_m * rng.uniform(-1.0, 1.0);
          p.position.push_back(c + core::Vec3::Constant(spec.radius_m * 1.5));
          p.radius.push_back(spec.radius_m * (1.0 - spec.polydispersity * rng.uniform()));
        }
  if (spec.shuffle)
    for (std::size_t k = p.radius.size(); k > 1; --k) {
      const std::size_t q = rng.below(k);
      std::swap(p.position[k - 1], p.position[q]);
      std::swap(p.radius[k - 1], p.radius[q]);
    }
  const std::size_t n = p.radius.size();
  p.material.assign(n, core::kMatrix);
  p.aggregate.assign(n, 0);  // one aggregate: every close pair bonded
  p.aggregate_class = {0};
  p.box_lo = core::Vec3::Zero();
  p.box_hi = core::Vec3::Constant(static_cast<double>(m) * cell + 2.0 * spec.radius_m);
  p.preset = "test-bonded-lattice";
  p.seed = spec.seed;
  p.bonds = core::find_bond_pairs(p, spec.gap_ratio, spec.seed, spec.weibull_shape);
  return p;
}

// Two spheres of radius r on the x axis, centres `distance` apart, in a large box.
inline core::Packing two_spheres(double r1, double r2, double distance) {
  core::Packing p;
  p.position = {core::Vec3(0, 0, 0), core::Vec3(distance, 0, 0)};
  p.radius = {r1, r2};
  p.material = {core::kMatrix, core::kMatrix};
  p.aggregate = {-1, -1};
  const double big = 10.0 * (r1 + r2 + distance);
  p.box_lo = core::Vec3::Constant(-big);
  p.box_hi = core::Vec3::Constant(big);
  p.preset = "test-two-spheres";
  return p;
}

// Switches every wall off (free space).
inline void walls_off(core::State& s) {
  for (auto& w : s.walls) w.mode = core::WallMode::kOff;
}

// A bonded lattice crushed by the top wall under gravity (weak bonds, 870 Pa: they break in
// tension and shear; the neighbour list is rebuilt on the way). crush_start() gives the state
// with the top wall on the highest sphere, moving down 0.4 % of a mean radius per step.
struct CrushSpec {
  std::size_t n_particles = 600;
  std::uint64_t seed = 21;
  int threads = 1;
  bool rebond = false;
  bool shuffle = false;  // particles in random order
  double unloading_ratio = 1.0;  // DemSettings::unloading_stiffness_ratio (plastic unbonded contacts)
};
struct Crush {
  core::Packing packing;
  core::Model model;
};
inline Crush crush_scene(const CrushSpec& spec) {
  Crush c;
  BondedPackingSpec ps;
  ps.n_particles = spec.n_particles;
  ps.seed = spec.seed;
  ps.shuffle = spec.shuffle;
  c.packing = bonded_lattice_packing(ps);
  core::MaterialParams m;
  m.young_Pa = 6.7e6;
  m.bond_strength_Pa = 870.0;
  core::DemSettings set;
  set.n_threads = spec.threads;
  set.rebond = spec.rebond;
  set.unloading_stiffness_ratio = spec.unloading_ratio;
  set.gravity_m_s2 = core::Vec3(0, 0, -9.81);
  set.density_scaling = 1e4;
  c.model = core::make_model(c.packing, {m}, set);
  return c;
}
inline core::State crush_start(const Crush& c) {
  core::State s = core::make_state(c.model, c.packing);
  double top = 0.0;
  for (std::size_t q = 0; q < c.model.n_particles; ++q) top = std::max(top, s.position[q].z() + c.model.radius[q]);
  s.walls[5].mode = core::WallMode::kVelocity;
  s.walls[5].position_m = top;
  s.walls[5].velocity_m_s = -0.004 * c.model.mean_radius / s.dt_s;
  return s;
}

}  // namespace drilos::test
