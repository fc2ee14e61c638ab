// Canonical throat order of a pore network (see canonical_network.hpp).
#include "canonical_network.hpp"

#include <algorithm>
#include <numeric>
#include <vector>

namespace drilos::core {

void canonicalize_throats(PoreNetwork& net) {
  const auto n = static_cast<std::size_t>(net.n_throats());
  const bool menisci = net.throat_meniscus_area.size() == n;
  // Orientation: pore 0 < pore 1 (the normal points from pore 0 to pore 1)
  for (std::size_t t = 0; t < n; ++t) {
    auto& p = net.throat_pores[t];
    if (p[0] > p[1]) {
      std::swap(p[0], p[1]);
      net.throat_normal[t] = -net.throat_normal[t];
    }
    // Vertex triple by ascending id, meniscus shares carried along
    auto& v = net.throat_vertex[t];
    std::array<int, 3> idx = {0, 1, 2};
    std::sort(idx.begin(), idx.end(), [&](int a, int b) { return v[static_cast<std::size_t>(a)] < v[static_cast<std::size_t>(b)]; });
    const auto v0 = v;
    for (std::size_t k = 0; k < 3; ++k) v[k] = v0[static_cast<std::size_t>(idx[k])];
    if (menisci) {
      const auto m0 = net.throat_meniscus_area[t];
      for (std::size_t k = 0; k < 3; ++k)
        net.throat_meniscus_area[t][k] = m0[static_cast<std::size_t>(idx[k])];
    }
  }
  // Order: by pore pair
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    return net.throat_pores[static_cast<std::size_t>(a)] < net.throat_pores[static_cast<std::size_t>(b)];
  });
  const auto permute = [&](auto& arr) {
    if (arr.size() != n) return;
    auto copy = arr;
    for (std::size_t t = 0; t < n; ++t) arr[t] = copy[static_cast<std::size_t>(order[t])];
  };
  permute(net.throat_pores);
  permute(net.throat_vertex);
  permute(net.throat_radius);
  permute(net.throat_entry_radius);
  permute(net.throat_area);
  permute(net.throat_normal);
  permute(net.throat_length);
  permute(net.throat_meniscus_area);
  // Pore → throat adjacency (CSR), throats ascending within each pore
  const auto n_pores = static_cast<std::size_t>(net.n_pores());
  net.pore_throat_offset.assign(n_pores + 1, 0);
  for (const auto& tp : net.throat_pores) {
    ++net.pore_throat_offset[static_cast<std::size_t>(tp[0]) + 1];
    ++net.pore_throat_offset[static_cast<std::size_t>(tp[1]) + 1];
  }
  for (std::size_t p = 0; p < n_pores; ++p) net.pore_throat_offset[p + 1] += net.pore_throat_offset[p];
  net.pore_throat.assign(static_cast<std::size_t>(net.pore_throat_offset[n_pores]), 0);
  std::vector<std::int32_t> fill(net.pore_throat_offset.begin(), net.pore_throat_offset.end() - 1);
  for (std::size_t t = 0; t < n; ++t) {
    net.pore_throat[static_cast<std::size_t>(fill[static_cast<std::size_t>(net.throat_pores[t][0])]++)] = static_cast<std::int32_t>(t);
    net.pore_throat[static_cast<std::size_t>(fill[static_cast<std::size_t>(net.throat_pores[t][1])]++)] = static_cast<std::int32_t>(t);
  }
}

}  // namespace drilos::core
