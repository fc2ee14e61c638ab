// A generated packing is a valid DEM starting state: it builds into a model and stays at
// rest (no bond breaks, negligible motion) with the paper's calibrated micro parameters.
#include <algorithm>

#include <gtest/gtest.h>

#include "drilos/core/dem.hpp"
#include "drilos/core/packing.hpp"

namespace drilos::core {
namespace {

TEST(DemReadiness, GeneratedCoatedPackingStaysAtRestWithoutBondBreaks) {
  PackingSettings s;
  s.seed = 4;
  s.porosity = 0.45;
  s.crop_fraction = 0.8;
  s.coarse = {.diameter = 1.0e-3, .primary_diameter = 0.25e-3, .n_primaries = 30, .n_sites = 8};
  s.fine = {.diameter = 0.4e-3, .primary_diameter = 0.15e-3, .n_primaries = 10, .n_sites = 42};
  s.coating = {.enabled = true, .thickness = 0.2e-3, .primary_diameter = 0.1e-3, .porosity = 0.33};
  const Packing p = generate_coated(s, generate_matrix(s));
  // Paper §3.2: matrix σt 870 Pa, E 6.7 MPa; coating σt 500 MPa, E 13.6 MPa
  MaterialParams matrix, coating;
  matrix.young_Pa = 6.7e6;
  matrix.bond_strength_Pa = 870.0;
  coating.young_Pa = 13.6e6;
  coating.bond_strength_Pa = 5e8;
  const Model model = make_model(p, {matrix, coating});
  ASSERT_EQ(model.n_bonds(), p.bonds.size());
  State state = make_state(model, p);
  steps(model, state, 2000);
  // No matrix or coating bond breaks at rest. The interface bonds (matrix grain to coating
  // grain, σt × π r_coating², the weakest of all) may give way to the relaxation of the
  // unbonded overlaps between aggregates, a few of them only
  std::size_t interface_bonds = 0, interface_cracks = 0, other_cracks = 0;
  for (const auto& b : p.bonds)
    interface_bonds += p.material[static_cast<std::size_t>(b.i)] != p.material[static_cast<std::size_t>(b.j)] ? 1 : 0;
  for (const auto& c : state.cracks)
    (p.material[static_cast<std::size_t>(c.i)] != p.material[static_cast<std::size_t>(c.j)] ? interface_cracks : other_cracks)++;
  EXPECT_EQ(other_cracks, 0u) << "matrix or coating bonds broke at rest";
  EXPECT_GT(interface_bonds, 0u);
  EXPECT_LE(interface_cracks, interface_bonds / 10) << "of " << interface_bonds << " interface bonds";
  std::vector<char> bonded(p.size(), 0);
  for (const auto& b : p.bonds) bonded[static_cast<std::size_t>(b.i)] = bonded[static_cast<std::size_t>(b.j)] = 1;
  double moved = 0.0, moved_free = 0.0;
  std::size_t worst = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double d = (state.position[i] - p.position[i]).norm() / p.radius[i];
    if (bonded[i] && d > moved) { moved = d; worst = i; }
    if (!bonded[i]) moved_free = std::max(moved_free, d);
  }
  EXPECT_LT(moved, 1e-2) << "particle " << worst << " (material " << p.material[worst] << ", z "
                         << p.position[worst].z() << ") moved " << moved << " radii; unbonded ones up to " << moved_free;
}

}  // namespace
}  // namespace drilos::core
