#pragma once
// Batch point location in a network's kept triangulation.
#include <vector>

#include "drilos/core/pore_network.hpp"

namespace drilos::core::detail {
// Pore containing each point, -1 where none. hint_particle[i] (optional, -1 for none): a
// particle near point i, whose cells start the walk.
std::vector<std::int32_t> locate_pores(const PoreNetwork& network, const std::vector<Vec3>& points,
                                       const std::vector<std::int32_t>& hint_particle = {});
}  // namespace drilos::core::detail
