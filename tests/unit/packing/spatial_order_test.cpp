// sort_spatially: a relabelling of the particles (the packing itself unchanged) that puts
// neighbours close in index, by layers from the top down.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <numeric>
#include <set>
#include <tuple>
#include <vector>

#include "drilos/core/packing.hpp"

namespace drilos::core {
namespace {

// A small two-class packing with a coating slab (the ci preset's sizes, another seed)
PackingSettings small() {
  PackingSettings s;
  s.seed = 23;
  s.coarse = {.diameter = 1.0e-3, .primary_diameter = 0.25e-3, .n_primaries = 30, .n_sites = 8};
  s.fine = {.diameter = 0.4e-3, .primary_diameter = 0.15e-3, .n_primaries = 10, .n_sites = 42};
  s.crop_fraction = 0.8;
  s.porosity = 0.45;
  s.coating = {.enabled = true, .thickness = 0.2e-3, .primary_diameter = 0.1e-3, .porosity = 0.33};
  return s;
}

using Grain = std::tuple<double, double, double, double, int, int>;  // x, y, z, r, material, aggregate
Grain grain(const Packing& p, std::size_t i) {
  return {p.position[i].x(), p.position[i].y(), p.position[i].z(), p.radius[i], p.material[i], p.aggregate[i]};
}

// Median over bonds of |i − j|: how far apart in memory bonded neighbours lie
double median_bond_span(const Packing& p) {
  std::vector<double> d;
  for (const auto& b : p.bonds) d.push_back(static_cast<double>(b.j - b.i));
  std::sort(d.begin(), d.end());
  return d.empty() ? 0.0 : d[d.size() / 2];
}

// Mean index distance between touching grains of different aggregates (what the DEM's
// threads and caches see beyond the bonds)
double mean_contact_span(const Packing& p) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double g = (p.position[i] - p.position[j]).norm() - p.radius[i] - p.radius[j];
      if (g < 0.05 * p.radius[i] && p.aggregate[i] != p.aggregate[j]) sum += static_cast<double>(j - i), ++n;
    }
  return n ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace

TEST(SpatialOrder, RelabelsTheParticlesAndBondsWithoutChangingThePacking) {
  const PackingSettings s = small();
  Packing p = generate_matrix(s);
  // A copy in the generator's order before the relabelling: reverse it (any permutation)
  Packing q = p;
  const std::size_t n = q.size();
  std::vector<std::int32_t> back(n);
  for (std::size_t k = 0; k < n; ++k) back[k] = static_cast<std::int32_t>(n - 1 - k);
  for (auto* v : {&q.aggregate, &q.material}) std::reverse(v->begin(), v->end());
  std::reverse(q.position.begin(), q.position.end());
  std::reverse(q.radius.begin(), q.radius.end());
  for (auto& b : q.bonds) {
    b.i = back[static_cast<std::size_t>(b.i)];
    b.j = back[static_cast<std::size_t>(b.j)];
    std::swap(b.i, b.j);
  }
  sort_spatially(q);
  ASSERT_EQ(q.size(), p.size());
  // the same grains, and the same bonds between the same grains with the same strengths
  std::multiset<Grain> a, b;
  for (std::size_t i = 0; i < n; ++i) a.insert(grain(p, i)), b.insert(grain(q, i));
  EXPECT_EQ(a, b);
  std::map<std::pair<Grain, Grain>, double> bonds_p, bonds_q;
  auto pair_of = [](const Grain& x, const Grain& y) { return x < y ? std::make_pair(x, y) : std::make_pair(y, x); };
  for (const auto& e : p.bonds) bonds_p[pair_of(grain(p, e.i), grain(p, e.j))] = e.strength_factor;
  for (const auto& e : q.bonds) {
    EXPECT_LT(e.i, e.j);
    bonds_q[pair_of(grain(q, e.i), grain(q, e.j))] = e.strength_factor;
  }
  EXPECT_EQ(bonds_p, bonds_q);
  EXPECT_TRUE(std::is_sorted(q.bonds.begin(), q.bonds.end(), [](const PackingBond& x, const PackingBond& y) {
    return x.i != y.i ? x.i < y.i : x.j < y.j;
  }));
  // generation already sorts: sorting its output again changes nothing; from the reversed
  // order the aggregates come in the same sequence
  Packing again = p;
  sort_spatially(again);
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(grain(again, i), grain(p, i)) << i;
  EXPECT_EQ(again.bonds.size(), p.bonds.size());
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(q.aggregate[i], p.aggregate[i]) << i;
  // aggregates stay contiguous
  std::map<int, std::pair<std::size_t, std::size_t>> span;
  std::map<int, std::size_t> count;
  for (std::size_t i = 0; i < n; ++i) {
    auto [it, fresh] = span.try_emplace(q.aggregate[i], i, i);
    it->second.second = i;
    ++count[q.aggregate[i]];
  }
  for (const auto& [agg, se] : span) EXPECT_EQ(se.second - se.first + 1, count[agg]) << "aggregate " << agg;
}

TEST(SpatialOrder, NeighboursLieCloseInIndexAndLayersRunFromTheTopDown) {
  PackingSettings s = small();
  s.coarse.n_sites = 27;  // a box of about three aggregates a side
  s.fine.n_sites = 140;
  const Packing m = generate_matrix(s);
  // the same packing with its aggregates in a random order
  Packing shuffled = m;
  {
    std::vector<std::int32_t> units(m.aggregate_class.size());
    std::iota(units.begin(), units.end(), 0);
    std::mt19937 rng(5);
    std::shuffle(units.begin(), units.end(), rng);
    std::vector<std::int32_t> rank(units.size());
    for (std::size_t k = 0; k < units.size(); ++k) rank[static_cast<std::size_t>(units[k])] = static_cast<std::int32_t>(k);
    std::vector<std::int32_t> perm(m.size());
    std::iota(perm.begin(), perm.end(), 0);
    std::stable_sort(perm.begin(), perm.end(), [&](std::int32_t x, std::int32_t y) {
      return rank[static_cast<std::size_t>(m.aggregate[static_cast<std::size_t>(x)])] <
             rank[static_cast<std::size_t>(m.aggregate[static_cast<std::size_t>(y)])];
    });
    for (std::size_t k = 0; k < m.size(); ++k) {
      const auto o = static_cast<std::size_t>(perm[k]);
      shuffled.position[k] = m.position[o];
      shuffled.radius[k] = m.radius[o];
      shuffled.aggregate[k] = m.aggregate[o];
    }
  }
  // touching grains of different aggregates: more than twice closer in index once sorted
  // (the box is ~3 layers high; the ratio grows with the number of layers)
  const double sorted_span = mean_contact_span(m), random_span = mean_contact_span(shuffled);
  EXPECT_LT(2.0 * sorted_span, random_span) << m.size() << " grains";
  EXPECT_LT(median_bond_span(m), 0.05 * static_cast<double>(m.size()));
  // the coated sample: the matrix first (its labels unchanged by the coating), the slab
  // after it, continuing the layers downwards: the first grain near the top, the last near
  // the bottom
  const Packing coated = generate_coated(small(), generate_matrix(small()));
  std::size_t first_coating = coated.size();
  for (std::size_t i = 0; i < coated.size(); ++i)
    if (coated.material[i] == kCoating) first_coating = std::min(first_coating, i);
  for (std::size_t i = first_coating; i < coated.size(); ++i) EXPECT_EQ(coated.material[i], kCoating) << i;
  const double h = coated.box_hi.z() - coated.box_lo.z();
  EXPECT_GT(coated.position.front().z(), coated.box_lo.z() + 0.6 * h);
  EXPECT_LT(coated.position.back().z(), coated.box_lo.z() + 0.1 * h);
}

}  // namespace drilos::core
