#pragma once
// Adapter over the pore module: a canonical throat order.
//
// build_pore_network() takes each throat from CGAL's finite-facet iterator, which picks the
// facet's representative cell by comparing cell handles, i.e. heap addresses. Two builds of
// the same packing in one process can therefore list the throats in a different order and
// orientation (seen: 238 of 1838 throats), and every sum over throats (meniscus forces,
// hence the DEM trajectory) changes in its last bits. This reorders the throats by their
// pore pair (p0 < p1, normal flipped with the swap), sorts each throat's vertex triple by
// particle id (carrying the meniscus shares) and rebuilds the pore → throat adjacency.
// What remains is the geometry computed from the vertex triple in the builder's order (a
// few throats differ in the last bit); the fix belongs in core/src/pore/network.cpp
// (orient each facet by pore index before computing its geometry).
#include "drilos/core/pore_network.hpp"

namespace drilos::core {
void canonicalize_throats(PoreNetwork& net);
}
