// Pendular bridges on the pore network (docs/physics.md §5; Yuan & Chareyre 2021): a
// Delaunay edge (i, j) whose incident pores have all drained carries a liquid bridge at the
// current suction; within its rupture distance it pulls the two spheres together.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "drilos/core/drainage_run.hpp"

namespace drilos::core {

void dry_edges(const PoreNetwork& network, const std::vector<std::uint8_t>& phase,
               std::vector<std::array<std::int32_t, 2>>& out) {
  out.clear();
  const auto n_pores = static_cast<std::size_t>(network.n_pores());
  // No air, no dry edge (every pressure step before the first invasion)
  bool any_air = false;
  for (std::size_t p = 0; p < n_pores && !any_air; ++p) any_air = phase[p] != kWater;
  if (!any_air) return;
  // Every (edge, wet?) incidence bucketed by the edge's smaller particle (counting sort:
  // linear, where a global sort of the incidences cost O(m log m)); scratch kept per thread
  struct Scratch {
    std::vector<std::int32_t> offset, cursor, partner, mark, unique;
    std::vector<std::uint8_t> wet, any_wet;
  };
  thread_local Scratch s;
  const auto n = static_cast<std::size_t>(std::max(network.n_particles, 0));
  s.offset.assign(n + 1, 0);
  auto for_each_edge = [&](auto&& visit) {
    for (std::size_t p = 0; p < n_pores; ++p) {
      const auto& v = network.pore_vertex[p];
      for (int a = 0; a < 4; ++a)
        for (int b = a + 1; b < 4; ++b) {
          if (is_face_vertex(v[a]) || is_face_vertex(v[b])) continue;
          visit(p, std::min(v[a], v[b]), std::max(v[a], v[b]));
        }
    }
  };
  for_each_edge([&](std::size_t, std::int32_t i, std::int32_t) { ++s.offset[static_cast<std::size_t>(i) + 1]; });
  for (std::size_t i = 0; i < n; ++i) s.offset[i + 1] += s.offset[i];
  s.partner.resize(static_cast<std::size_t>(s.offset[n]));
  s.wet.resize(s.partner.size());
  s.mark.assign(n, -1);
  s.any_wet.assign(n, 0);
  {
    std::vector<std::int32_t>& cursor = s.cursor;
    cursor.assign(s.offset.begin(), s.offset.end() - 1);
    for_each_edge([&](std::size_t p, std::int32_t i, std::int32_t j) {
      const auto k = static_cast<std::size_t>(cursor[static_cast<std::size_t>(i)]++);
      s.partner[k] = j;
      s.wet[k] = phase[p] == kWater ? 1 : 0;
    });
  }
  // Per particle i: its distinct partners j > i, in increasing order; an edge is dry when
  // none of its incidences is wet
  for (std::size_t i = 0; i < n; ++i) {
    s.unique.clear();
    for (auto k = static_cast<std::size_t>(s.offset[i]); k < static_cast<std::size_t>(s.offset[i + 1]); ++k) {
      const auto j = static_cast<std::size_t>(s.partner[k]);
      if (s.mark[j] != static_cast<std::int32_t>(i)) {
        s.mark[j] = static_cast<std::int32_t>(i);
        s.any_wet[j] = 0;
        s.unique.push_back(static_cast<std::int32_t>(j));
      }
      s.any_wet[j] |= s.wet[k];
    }
    std::sort(s.unique.begin(), s.unique.end());
    for (const std::int32_t j : s.unique)
      if (!s.any_wet[static_cast<std::size_t>(j)]) out.push_back({static_cast<std::int32_t>(i), j});
  }
}

BridgeSummary add_bridge_forces(const std::vector<std::array<std::int32_t, 2>>& edges,
                                const std::vector<Vec3>& position, const std::vector<double>& radius,
                                BridgeSolver& solver, std::vector<Vec3>& force) {
  BridgeSummary s;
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

BridgeSummary add_bridge_forces(const std::vector<std::array<std::int32_t, 2>>& edges,
                                const std::vector<Vec3>& position, const std::vector<double>& radius,
                                double pc, double gamma, BridgeLaw law, std::vector<Vec3>& force) {
  if (edges.empty() || !(pc > 0.0)) return {};
  BridgeSolver solver(pc, gamma, law);
  return add_bridge_forces(edges, position, radius, solver, force);
}

}  // namespace drilos::core
