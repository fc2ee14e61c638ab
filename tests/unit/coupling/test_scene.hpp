#pragma once
// Seeded sphere packings built inside tests and benchmarks (shared, not copied): an FCC
// lattice of spheres with jittered radii and centres and random vacancies (the vacancies
// open larger pores that drain first), cut into blocks that act as aggregates: bonds join
// touching or nearly touching spheres of the same block, blocks meet in frictional contacts.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drilos/base/random.hpp"
#include "drilos/core/packing_data.hpp"

namespace drilos::test {

struct SceneSettings {
  int cells_x = 4, cells_y = 4, cells_z = 4;  // FCC unit cells per axis (4 sites each)
  double radius = 1.0e-4;          // [m] nominal radius (nearest-neighbour distance 2 r)
  double radius_spread = 0.1;      // radii uniform in r (1 − spread − 0.02 … 1 − 0.02)
  int radius_classes = 0;          // > 0: radii take this many discrete values in that range
                                   // (real packings have a few primary sizes)
  double jitter = 0.01;            // centre jitter, fraction of r per coordinate
  double vacancy_fraction = 0.1;   // sites left empty
  int blocks_per_axis = 2;         // aggregates: blocks_per_axis³ blocks
  double bond_gap_ratio = 0.3;     // bond when gap ≤ ratio × min(r1, r2)
  double weibull_shape = 1.5;
  std::uint64_t seed = 1;
};

inline core::Packing fcc_packing(const SceneSettings& s) {
  core::Packing p;
  Rng rng(s.seed);
  const double r = s.radius, a = 2.0 * std::sqrt(2.0) * r;  // FCC lattice constant
  const double offsets[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  const int n[3] = {s.cells_x, s.cells_y, s.cells_z};
  // Box: extreme sites one radius from the faces
  p.box_lo = core::Vec3::Zero();
  p.box_hi = core::Vec3(2 * r + a * (n[0] - 0.5), 2 * r + a * (n[1] - 0.5), 2 * r + a * (n[2] - 0.5));
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i)
        for (const auto& o : offsets) {
          const double u = rng.uniform();  // drawn for every site: vacancies keep the stream
          double u_r = rng.uniform();
          if (s.radius_classes > 0)
            u_r = std::floor(u_r * s.radius_classes) / std::max(1, s.radius_classes - 1);
          const double rad = r * (1.0 - 0.02 - s.radius_spread * std::min(u_r, 1.0));
          core::Vec3 c(r + a * (i + o[0]), r + a * (j + o[1]), r + a * (k + o[2]));
          for (int d = 0; d < 3; ++d) c[d] += s.jitter * r * (2.0 * rng.uniform() - 1.0);
          if (u < s.vacancy_fraction) continue;
          for (int d = 0; d < 3; ++d) c[d] = std::clamp(c[d], p.box_lo[d] + rad, p.box_hi[d] - rad);
          p.position.push_back(c);
          p.radius.push_back(rad);
          p.material.push_back(core::kMatrix);
          const int b = s.blocks_per_axis;
          const auto block = [&](int axis) {
            return std::min(b - 1, static_cast<int>(b * (c[axis] - p.box_lo[axis]) /
                                                    (p.box_hi[axis] - p.box_lo[axis])));
          };
          p.aggregate.push_back(block(0) + b * (block(1) + b * block(2)));
        }
  const int n_blocks = s.blocks_per_axis * s.blocks_per_axis * s.blocks_per_axis;
  p.aggregate_class.assign(static_cast<std::size_t>(n_blocks), 0);
  // Bonds within a block (brute force: test packings are small)
  const double gamma_1 = std::tgamma(1.0 + 1.0 / s.weibull_shape);
  Rng bond_rng(derive_seed(s.seed, 1));
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.aggregate[i] != p.aggregate[j]) continue;
      const double gap = (p.position[j] - p.position[i]).norm() - p.radius[i] - p.radius[j];
      if (gap > s.bond_gap_ratio * std::min(p.radius[i], p.radius[j])) continue;
      p.bonds.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                         bond_rng.weibull(s.weibull_shape) / gamma_1});
    }
  p.preset = "test-fcc";
  p.seed = s.seed;
  p.description = "FCC test packing with vacancies";
  return p;
}

}  // namespace drilos::test
