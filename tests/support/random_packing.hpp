#pragma once
// Scene builder shared by the pore/drainage tests and benchmarks: a seeded random sequential
// addition (RSA) of non-overlapping polydisperse spheres in a cube, largest first.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "drilos/base/random.hpp"
#include "drilos/core/packing_data.hpp"

namespace drilos::test {

struct RsaPacking {
  std::vector<core::Vec3> position;  // [m]
  std::vector<double> radius;        // [m]
  core::Vec3 box_lo = core::Vec3::Zero(), box_hi = core::Vec3::Zero();
};

// n spheres with radii uniform in [r_min, r_max] [m]; the cube is sized for a solid
// fraction `solid_fraction`. `walls_crossed`: how many box walls a sphere may cut (0 or 1).
inline RsaPacking rsa_packing(int n, double r_min, double r_max, double solid_fraction,
                              std::uint64_t seed, int walls_crossed = 0) {
  Rng rng(seed);
  RsaPacking pk;
  std::vector<double> radii(n);
  double v = 0.0;
  for (auto& r : radii) { r = rng.uniform(r_min, r_max); v += 4.0 / 3.0 * std::numbers::pi * r * r * r; }
  std::sort(radii.begin(), radii.end(), std::greater<>());
  const double L = std::cbrt(v / solid_fraction);
  pk.box_hi = core::Vec3(L, L, L);
  const double cell = 2.0 * r_max;
  const int nc = std::max(1, static_cast<int>(L / cell));
  auto key = [&](int i, int j, int k) { return (static_cast<std::int64_t>(i) * nc + j) * nc + k; };
  auto cell_of = [&](double x) { return std::clamp(static_cast<int>(x / L * nc), 0, nc - 1); };
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  for (const double r : radii) {
    for (int attempt = 0; attempt < 20000; ++attempt) {
      core::Vec3 c(rng.uniform(0.0, L), rng.uniform(0.0, L), rng.uniform(0.0, L));
      int crossed = 0;
      for (int a = 0; a < 3; ++a) crossed += (c[a] < r) + (c[a] > L - r);
      if (crossed > walls_crossed) continue;
      const int ci = cell_of(c.x()), cj = cell_of(c.y()), ck = cell_of(c.z());
      bool ok = true;
      for (int i = std::max(0, ci - 1); ok && i <= std::min(nc - 1, ci + 1); ++i)
        for (int j = std::max(0, cj - 1); ok && j <= std::min(nc - 1, cj + 1); ++j)
          for (int k = std::max(0, ck - 1); ok && k <= std::min(nc - 1, ck + 1); ++k) {
            const auto it = grid.find(key(i, j, k));
            if (it == grid.end()) continue;
            for (const int q : it->second)
              if ((pk.position[q] - c).norm() < pk.radius[q] + r) { ok = false; break; }
          }
      if (!ok) continue;
      grid[key(ci, cj, ck)].push_back(static_cast<int>(pk.radius.size()));
      pk.position.push_back(c);
      pk.radius.push_back(r);
      break;
    }
  }
  return pk;
}

}  // namespace drilos::test

namespace drilos::test {

// A dense polydisperse packing: face-centred cubic lattice of nx × ny × nz cells (4 spheres
// each) with lattice spacing a [m], radii shrunk by a random factor in [1 − shrink_max, 1]
// from the touching radius a / (2√2) and centres jittered by up to `jitter` × the room left,
// so no two spheres overlap. Centres start a / 4 from the walls (spheres cut the walls).
inline RsaPacking fcc_packing(int nx, int ny, int nz, double a, double shrink_max, double jitter,
                              std::uint64_t seed) {
  Rng rng(seed);
  RsaPacking pk;
  pk.box_hi = core::Vec3(nx * a, ny * a, nz * a);
  const double r_touch = a / (2.0 * std::sqrt(2.0));
  const core::Vec3 basis[4] = {core::Vec3(0, 0, 0), core::Vec3(0.5, 0.5, 0), core::Vec3(0.5, 0, 0.5),
                               core::Vec3(0, 0.5, 0.5)};
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k)
        for (const auto& b : basis) {
          const double r = r_touch * (1.0 - shrink_max * rng.uniform());
          // Move within the room left by the shrink (half of it, so neighbours never meet)
          const double room = 0.5 * (r_touch - r) * jitter;
          core::Vec3 c = (core::Vec3(i, j, k) + b) * a + core::Vec3(0.25 * a, 0.25 * a, 0.25 * a);
          c += room * core::Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)) / std::sqrt(3.0);
          pk.position.push_back(c);
          pk.radius.push_back(r);
        }
  return pk;
}

}  // namespace drilos::test
