#pragma once
// Every pair (i < j) of spheres whose surfaces are at most `gap_ratio` × min(R_i, R_j)
// apart (touching and overlapping pairs included), visited in increasing (i, j) order.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "drilos/core/packing_data.hpp"

namespace drilos::core::detail {

template <class F>
void for_each_near_pair(const std::vector<Vec3>& x, const std::vector<double>& r, double gap_ratio, F&& f) {
  const std::size_t n = x.size();
  if (n < 2) return;
  double r_max = 0.0;
  Vec3 lo = x[0], hi = x[0];
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, r[i]);
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
  }
  // Cell list, cells of the largest reach; neighbours sorted so that j ascends
  const double cell = (2.0 + gap_ratio) * r_max;
  std::int64_t dim[3];
  for (int a = 0; a < 3; ++a) dim[a] = std::max<std::int64_t>(1, static_cast<std::int64_t>((hi[a] - lo[a]) / cell) + 1);
  auto cidx = [&](const Vec3& q, int a) {
    return std::min<std::int64_t>(dim[a] - 1, static_cast<std::int64_t>((q[a] - lo[a]) / cell));
  };
  std::vector<std::vector<std::int32_t>> cells(static_cast<std::size_t>(dim[0] * dim[1] * dim[2]));
  for (std::size_t i = 0; i < n; ++i)
    cells[static_cast<std::size_t>((cidx(x[i], 2) * dim[1] + cidx(x[i], 1)) * dim[0] + cidx(x[i], 0))].push_back(
        static_cast<std::int32_t>(i));
  std::vector<std::int32_t> partners;
  for (std::size_t i = 0; i < n; ++i) {
    partners.clear();
    for (std::int64_t dz = -1; dz <= 1; ++dz)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dx = -1; dx <= 1; ++dx) {
          const std::int64_t cx = cidx(x[i], 0) + dx, cy = cidx(x[i], 1) + dy, cz = cidx(x[i], 2) + dz;
          if (cx < 0 || cy < 0 || cz < 0 || cx >= dim[0] || cy >= dim[1] || cz >= dim[2]) continue;
          for (std::int32_t j : cells[static_cast<std::size_t>((cz * dim[1] + cy) * dim[0] + cx)]) {
            const auto uj = static_cast<std::size_t>(j);
            if (uj <= i) continue;
            const double reach = r[i] + r[uj] + gap_ratio * std::min(r[i], r[uj]);
            if ((x[uj] - x[i]).squaredNorm() <= reach * reach) partners.push_back(j);
          }
        }
    std::sort(partners.begin(), partners.end());
    for (std::int32_t j : partners) f(i, static_cast<std::size_t>(j));
  }
}

}  // namespace drilos::core::detail
