// Pendular bridges on the pore network (PHYSICS §5; Yuan & Chareyre 2021): a Delaunay edge
// (i, j) whose incident pores have all drained carries a liquid bridge at the current
// suction; within its rupture distance it pulls the two spheres together.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "drilos/core/drainage_run.hpp"

namespace drilos::core {

void dry_edges(const PoreNetwork& network, const std::vector<std::uint8_t>& phase,
               std::vector<std::array<std::int32_t, 2>>& out) {
  out.clear();
  // Every (edge, wet?) incidence as one key: ((i << 31 | j) << 1) | wet, i < j < 2^31
  std::vector<std::uint64_t> keys;
  keys.reserve(6 * static_cast<std::size_t>(network.n_pores()));
  for (std::int32_t p = 0; p < network.n_pores(); ++p) {
    const auto& v = network.pore_vertex[static_cast<std::size_t>(p)];
    const std::uint64_t wet = phase[static_cast<std::size_t>(p)] == kWater ? 1u : 0u;
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) {
        if (is_face_vertex(v[a]) || is_face_vertex(v[b])) continue;
        const auto i = static_cast<std::uint64_t>(std::min(v[a], v[b]));
        const auto j = static_cast<std::uint64_t>(std::max(v[a], v[b]));
        keys.push_back((((i << 31) | j) << 1) | wet);
      }
    }
  }
  std::sort(keys.begin(), keys.end());
  // An edge is dry when its largest key (wet flag last) has the flag clear
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::uint64_t edge = keys[k] >> 1;
    if (k + 1 < keys.size() && (keys[k + 1] >> 1) == edge) continue;
    if (keys[k] & 1u) continue;
    out.push_back({static_cast<std::int32_t>(edge >> 31),
                   static_cast<std::int32_t>(edge & ((std::uint64_t{1} << 31) - 1))});
  }
}

BridgeSummary add_bridge_forces(const std::vector<std::array<std::int32_t, 2>>& edges,
                                const std::vector<Vec3>& position, const std::vector<double>& radius,
                                double pc, double gamma, BridgeLaw law, std::vector<Vec3>& force) {
  BridgeSummary s;
  if (edges.empty() || !(pc > 0.0)) return s;
  BridgeSolver solver(pc, gamma, law);
  for (const auto& e : edges) {
    const auto i = static_cast<std::size_t>(e[0]), j = static_cast<std::size_t>(e[1]);
    const Vec3 d = position[j] - position[i];
    const double dist = d.norm();
    if (!(dist > 0.0)) continue;
    // Bridge at the current separation; equal and opposite, along the line of centres
    const PendularBridge b = solver(radius[i], radius[j], dist - radius[i] - radius[j]);
    if (!b.exists) continue;
    const Vec3 f = (b.force / dist) * d;  // on i, towards j
    force[i] += f;
    force[j] -= f;
    ++s.n_bridges;
    s.total_force += b.force;
  }
  return s;
}

}  // namespace drilos::core
