#pragma once
// Batch point location in a network's kept triangulation (walking from the previous hit).
#include <vector>

#include "drilos/core/pore_network.hpp"

namespace drilos::core::detail {
// Pore containing each point, -1 where none.
std::vector<std::int32_t> locate_pores(const PoreNetwork& network, const std::vector<Vec3>& points);
}  // namespace drilos::core::detail
