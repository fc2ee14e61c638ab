// Sub-resolution (textural) pores: which elements take the real primaries' radii, and what
// that does to the drainage of an aggregate's interior.
#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <set>
#include <string>

#include "../../support/random_packing.hpp"
#include "drilos/base/error.hpp"
#include "drilos/core/drainage.hpp"

using namespace drilos::core;

namespace {

// An RSA packing cut into regions: x < L/3 aggregate 0 (coarse), L/3 ≤ x < 2L/3 aggregate 1
// (fine), the rest coating below mid-height and loose grains above.
Packing regions_packing(std::uint64_t seed) {
  const auto rsa = drilos::test::rsa_packing(500, 40e-6, 120e-6, 0.30, seed, 0);
  Packing p;
  p.position = rsa.position;
  p.radius = rsa.radius;
  p.box_lo = rsa.box_lo;
  p.box_hi = rsa.box_hi;
  p.aggregate_class = {0, 1};
  const double L = rsa.box_hi.x();
  for (const auto& x : p.position) {
    const int region = std::min(2, static_cast<int>(3.0 * x.x() / L));
    p.aggregate.push_back(region < 2 ? region : -1);
    p.material.push_back(region == 2 && x.z() < 0.5 * L ? kCoating : kMatrix);
  }
  return p;
}

TexturalPores fine_primaries() {
  TexturalPores t;
  t.enabled = true;
  t.coarse_diameter_m = 12e-6;  // all three well below the 80–240 µm grains: no cap
  t.fine_diameter_m = 8e-6;
  t.coating_diameter_m = 5e-6;
  return t;
}

// The textural diameter of a particle's group from first principles (-1: none)
double real_diameter(const Packing& p, std::size_t i, const TexturalPores& t) {
  if (p.material[i] == kCoating) return t.coating_diameter_m;
  if (p.aggregate[i] == 0) return t.coarse_diameter_m;
  if (p.aggregate[i] == 1) return t.fine_diameter_m;
  return -1.0;
}

// Group key of a particle: 0, 1 (the aggregates), 2 (coating) or -1 (face vertex, loose grain)
int key(const Packing& p, std::int32_t v) {
  if (is_face_vertex(v)) return -1;
  const auto i = static_cast<std::size_t>(v);
  if (p.material[i] == kCoating) return 2;
  return p.aggregate[i];
}

template <std::size_t N>
bool one_group(const Packing& p, const std::array<std::int32_t, N>& ids) {
  std::set<int> keys;
  for (const auto v : ids) keys.insert(key(p, v));
  return keys.size() == 1 && *keys.begin() >= 0;
}

}  // namespace

TEST(TexturalPores, OnlyThroatsAndPoresInsideOneAggregateOrTheCoatingTakeTheRealPrimariesRadii) {
  const Packing pk = regions_packing(5);
  const TexturalPores t = fine_primaries();
  const PoreNetwork resolved = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  PoreNetwork net = resolved;
  const TexturalCount n = apply_textural_pores(net, textural_groups(pk, t));
  std::int64_t throats = 0, pores = 0, kinds = 0;
  std::set<int> seen;
  for (std::size_t k = 0; k < net.throat_vertex.size(); ++k) {
    const auto& v = net.throat_vertex[k];
    EXPECT_EQ(net.throat_radius[k], resolved.throat_radius[k]);  // geometry keeps resolved sizes
    if (!one_group(pk, v)) {
      EXPECT_EQ(net.throat_entry_radius[k], resolved.throat_entry_radius[k]) << "throat " << k;
      continue;
    }
    ++throats;
    seen.insert(key(pk, v[0]));
    // d_real / d_model averaged over the three grains
    double ratio = 0.0;
    for (const auto i : v) ratio += real_diameter(pk, i, t) / (2.0 * pk.radius[i]) / 3.0;
    EXPECT_NEAR(net.throat_entry_radius[k], ratio * resolved.throat_entry_radius[k],
                1e-12 * resolved.throat_entry_radius[k]);
  }
  for (std::size_t k = 0; k < net.pore_vertex.size(); ++k) {
    if (!one_group(pk, net.pore_vertex[k])) {
      EXPECT_EQ(net.pore_radius[k], resolved.pore_radius[k]);
      continue;
    }
    ++pores;
    EXPECT_LT(net.pore_radius[k], 0.126 * resolved.pore_radius[k] + 1e-30);  // ratio ≤ 12/(2·40) µm
  }
  kinds = static_cast<std::int64_t>(seen.size());
  EXPECT_EQ(n.throats, throats);
  EXPECT_EQ(n.pores, pores);
  EXPECT_EQ(kinds, 3);  // both aggregates and the coating have inner throats
  EXPECT_GT(throats, 0);
  EXPECT_LT(throats, static_cast<std::int64_t>(net.throat_vertex.size()));
}

TEST(TexturalPores, AnAggregatesInteriorStaysSaturatedUntilTheRealPrimariesLetAirIn) {
  const Packing pk = regions_packing(9);
  const TexturalPores t = fine_primaries();
  PoreNetwork net = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  const PoreNetwork resolved = net;
  apply_textural_pores(net, textural_groups(pk, t));
  // An interior pore's four facets all lie inside its group, so air reaches it only through
  // a scaled throat: below the lowest scaled entry pressure every interior pore holds water
  DrainageSettings s;
  s.trapping = false;
  double pc_entry = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < net.throat_vertex.size(); ++k)
    if (one_group(pk, net.throat_vertex[k]) && net.throat_entry_radius[k] > 0.0)
      pc_entry = std::min(pc_entry, s.surface_tension / net.throat_entry_radius[k]);
  ASSERT_TRUE(std::isfinite(pc_entry));
  const double pc = 0.999 * pc_entry;
  auto interior_drained = [&](const PoreNetwork& n, double at) {
    auto st = saturated_state(n, s);
    invade(n, st, at, s);
    std::int64_t k = 0;
    for (std::int32_t p = 0; p < n.n_pores(); ++p)
      if (one_group(pk, n.pore_vertex[p]) && st.phase[p] == kAir) ++k;
    return k;
  };
  std::int64_t interior = 0;
  for (std::int32_t p = 0; p < net.n_pores(); ++p) interior += one_group(pk, net.pore_vertex[p]);
  EXPECT_EQ(interior_drained(net, pc), 0);
  // The resolved network drains most of the same interior at that pressure...
  EXPECT_GT(interior_drained(resolved, pc), interior / 2);
  // ... and the textural one does too once pc exceeds the real primaries' entry pressures
  EXPECT_GT(interior_drained(net, 100.0 * pc_entry), interior / 2);
}

TEST(TexturalPores, DisabledChangesNothingAndBadInputsAreNamed) {
  const Packing pk = regions_packing(5);
  TexturalPores off;
  EXPECT_TRUE(textural_groups(pk, off).empty());
  PoreNetwork net = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  const auto before = net.throat_entry_radius;
  EXPECT_EQ(apply_textural_pores(net, textural_groups(pk, off)).throats, 0);
  EXPECT_EQ(net.throat_entry_radius, before);
  // A primary larger than the model's grain leaves the grain's radii as they are (ratio ≤ 1)
  TexturalPores coarse = fine_primaries();
  coarse.coarse_diameter_m = coarse.fine_diameter_m = coarse.coating_diameter_m = 1e-3;
  const auto g = textural_groups(pk, coarse);
  for (const double r : g.scale) EXPECT_EQ(r, 1.0);
  TexturalPores bad = fine_primaries();
  bad.fine_diameter_m = 0.0;
  try {
    textural_groups(pk, bad);
    ADD_FAILURE() << "no error for a zero diameter";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("textural_fine_diameter"), std::string::npos) << e.what();
  }
  PoreNetworkSettings forces_only;
  forces_only.compute_throat_radii = false;
  PoreNetwork light = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi, forces_only);
  EXPECT_THROW(apply_textural_pores(light, textural_groups(pk, fine_primaries())), drilos::Error);
}
