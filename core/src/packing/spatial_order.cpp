// Spatial order of a packing's particles (packing.hpp: sort_spatially).
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "drilos/core/packing.hpp"

namespace drilos::core {
namespace {

// Interleaves the low 16 bits of x and y (2-D Morton code).
std::uint32_t morton2(std::uint32_t x, std::uint32_t y) {
  auto spread = [](std::uint32_t v) {
    v &= 0xFFFFu;
    v = (v | (v << 8)) & 0x00FF00FFu;
    v = (v | (v << 4)) & 0x0F0F0F0Fu;
    v = (v | (v << 2)) & 0x33333333u;
    v = (v | (v << 1)) & 0x55555555u;
    return v;
  };
  return spread(x) | (spread(y) << 1);
}

}  // namespace

void sort_spatially(Packing& p) {
  const std::size_t n = p.size();
  if (n < 2) return;
  // Units that move as one in the order: an aggregate's primaries, or a single grain
  std::vector<std::int32_t> unit(n);
  std::vector<std::int32_t> agg_unit(p.aggregate_class.size(), -1);
  std::int32_t n_units = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t a = p.aggregate[i];
    if (a >= 0 && static_cast<std::size_t>(a) < agg_unit.size()) {
      if (agg_unit[static_cast<std::size_t>(a)] < 0) agg_unit[static_cast<std::size_t>(a)] = n_units++;
      unit[i] = agg_unit[static_cast<std::size_t>(a)];
    } else {
      unit[i] = n_units++;
    }
  }
  const auto nu = static_cast<std::size_t>(n_units);
  std::vector<Vec3> centre(nu, Vec3::Zero());
  std::vector<double> count(nu, 0.0), extent(nu, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    centre[static_cast<std::size_t>(unit[i])] += p.position[i];
    count[static_cast<std::size_t>(unit[i])] += 1.0;
  }
  for (std::size_t u = 0; u < nu; ++u) centre[u] /= count[u];
  double layer = 0.0;  // the largest unit diameter [m]
  for (std::size_t i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(unit[i]);
    extent[u] = std::max(extent[u], (p.position[i] - centre[u]).norm() + p.radius[i]);
    layer = std::max(layer, 2.0 * extent[u]);
  }
  Vec3 lo = centre[0], hi = centre[0];
  for (const Vec3& c : centre) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  // Key: the layer (descending z: a coating slab appended below the matrix continues it),
  // then the 2-D Morton code of the centre in cells of the layer's thickness
  const double cell = layer > 0.0 ? layer : 1.0;
  std::vector<std::uint64_t> key(nu);
  for (std::size_t u = 0; u < nu; ++u) {
    const auto q = [&](int a) {
      return static_cast<std::uint32_t>(std::clamp((centre[u][a] - lo[a]) / cell, 0.0, 65535.0));
    };
    const std::uint64_t z_layer = 0xFFFFu - q(2);
    key[u] = (z_layer << 32) | morton2(q(0), q(1));
  }
  std::vector<std::int32_t> order(nu);
  std::iota(order.begin(), order.end(), 0);
  // (ties, units in one cell: by height, then y, then x, so that the order does not depend
  // on the labels it starts from)
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    const auto ua = static_cast<std::size_t>(a), ub = static_cast<std::size_t>(b);
    if (key[ua] != key[ub]) return key[ua] < key[ub];
    const Vec3 &ca = centre[ua], &cb = centre[ub];
    if (ca.z() != cb.z()) return ca.z() > cb.z();
    if (ca.y() != cb.y()) return ca.y() < cb.y();
    if (ca.x() != cb.x()) return ca.x() < cb.x();
    return a < b;
  });
  std::vector<std::int32_t> rank(nu);
  for (std::size_t k = 0; k < nu; ++k) rank[static_cast<std::size_t>(order[k])] = static_cast<std::int32_t>(k);
  // Particles by the rank of their unit, in their old order within it
  std::vector<std::int32_t> perm(n);  // perm[new] = old
  std::iota(perm.begin(), perm.end(), 0);
  std::stable_sort(perm.begin(), perm.end(), [&](std::int32_t a, std::int32_t b) {
    return rank[static_cast<std::size_t>(unit[static_cast<std::size_t>(a)])] <
           rank[static_cast<std::size_t>(unit[static_cast<std::size_t>(b)])];
  });
  std::vector<std::int32_t> new_index(n);
  for (std::size_t k = 0; k < n; ++k) new_index[static_cast<std::size_t>(perm[k])] = static_cast<std::int32_t>(k);
  auto permute = [&](auto& v) {
    auto w = v;
    for (std::size_t k = 0; k < n; ++k) w[k] = v[static_cast<std::size_t>(perm[k])];
    v = std::move(w);
  };
  permute(p.position);
  permute(p.radius);
  permute(p.material);
  permute(p.aggregate);
  for (PackingBond& b : p.bonds) {
    b.i = new_index[static_cast<std::size_t>(b.i)];
    b.j = new_index[static_cast<std::size_t>(b.j)];
    if (b.i > b.j) std::swap(b.i, b.j);
  }
  std::stable_sort(p.bonds.begin(), p.bonds.end(),
                   [](const PackingBond& a, const PackingBond& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
}

}  // namespace drilos::core
