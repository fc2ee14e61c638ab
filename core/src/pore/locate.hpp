#pragma once
// Batch point location in a network's kept triangulation.
#include <vector>

#include "drilos/core/pore_network.hpp"

namespace drilos::core::detail {
// The old pore (of `network`) holding each pore centre of `new_net`, -1 where none: the same
// cells as walks that start from a cell of a real vertex of each new pore (the former scheme),
// since the cell that holds a point inside it does not depend on where the walk starts,
// but each walk of a pore that `network` already had (same four vertices; most of them after
// a small move) starts in that pore's own cell, which mostly still holds the centre.
std::vector<std::int32_t> locate_pore_centres(const PoreNetwork& network, const PoreNetwork& new_net);
}  // namespace drilos::core::detail
