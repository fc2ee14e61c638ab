// Pore network of random sphere packings: tiling of the box, force balance, consistency.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "../../support/random_packing.hpp"
#include "drilos/base/error.hpp"
#include "drilos/core/drainage.hpp"
#include "drilos/core/pore_network.hpp"

using namespace drilos::core;
using drilos::test::rsa_packing;

namespace {
constexpr double kPi = std::numbers::pi;

// Σ sphere volume inside the box (spheres cross at most one wall here).
double clipped_solid_volume(const drilos::test::RsaPacking& pk) {
  double solid = 0.0;
  for (std::size_t i = 0; i < pk.radius.size(); ++i) {
    const double r = pk.radius[i];
    double v = 4.0 / 3.0 * kPi * r * r * r;
    for (int a = 0; a < 3; ++a)
      for (const double h : {pk.position[i][a] - pk.box_lo[a], pk.box_hi[a] - pk.position[i][a]})
        if (h < r) { const double t = r - h; v -= kPi * t * t * (3 * r - t) / 3.0; }
    solid += v;
  }
  return solid;
}

const drilos::test::RsaPacking& packing() {
  static const auto pk = rsa_packing(400, 40e-6, 120e-6, 0.30, 42, 1);
  return pk;
}
const PoreNetwork& network() {
  static const PoreNetwork net = build_pore_network(packing().position, packing().radius, packing().box_lo, packing().box_hi);
  return net;
}
}  // namespace

TEST(PoreNetwork, PoreVolumesSumToBoxVoidVolume) {
  for (const auto& [n, phi, seed] : {std::tuple{400, 0.30, 42}, std::tuple{300, 0.22, 7}}) {
    const auto pk = rsa_packing(n, 40e-6, 120e-6, phi, static_cast<std::uint64_t>(seed), 1);
    const auto net = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
    double sum = 0.0;
    for (const double v : net.pore_volume) { ASSERT_GE(v, 0.0); sum += v; }
    const Vec3 size = pk.box_hi - pk.box_lo;
    const double void_volume = size.prod() - clipped_solid_volume(pk);
    EXPECT_NEAR(sum / void_volume, 1.0, 0.005) << "n = " << n;
  }
}

TEST(PoreNetwork, UniformPressureGivesZeroNetForceOnEveryParticle) {
  const auto& net = network();
  const auto& pk = packing();
  for (const double P : {-1000.0, 250.0}) {
    std::vector<double> pressure(net.n_pores(), P);
    std::vector<Vec3> force;
    std::array<Vec3, 6> wall{};
    pressure_forces(net, pressure, force, &wall);
    ASSERT_EQ(force.size(), pk.radius.size());
    for (std::size_t i = 0; i < force.size(); ++i)
      EXPECT_LT(force[i].norm() / (std::abs(P) * kPi * pk.radius[i] * pk.radius[i]), 1e-9) << "particle " << i;
    // Each wall is pushed outwards by P × its area (the boundary pores tile the faces)
    const Vec3 size = pk.box_hi - pk.box_lo;
    for (int f = 0; f < 6; ++f) {
      const int axis = f / 2;
      const double area = size.prod() / size[axis];
      const double expected = (f % 2 == 0 ? -1.0 : 1.0) * P * area;
      EXPECT_NEAR(wall[f][axis], expected, 1e-9 * std::abs(expected)) << "face " << f;
      EXPECT_NEAR(wall[f].norm(), std::abs(expected), 1e-9 * std::abs(expected));
    }
  }
}

TEST(PoreNetwork, PressureForceOnAnIsolatedWetSphereSidePushesItAway) {
  // Pressure only in the pores around one sphere's +x side: the net force points to −x
  const auto& net = network();
  const auto& pk = packing();
  std::int32_t target = -1;
  for (std::int32_t i = 0; i < net.n_particles && target < 0; ++i) {
    bool interior = true;
    for (int a = 0; a < 3; ++a)
      interior &= pk.position[i][a] - pk.box_lo[a] > 3e-4 && pk.box_hi[a] - pk.position[i][a] > 3e-4;
    if (interior) target = i;
  }
  ASSERT_GE(target, 0);
  std::vector<double> pressure(net.n_pores(), 0.0);
  for (std::int32_t p = 0; p < net.n_pores(); ++p)
    for (const auto v : net.pore_vertex[p])
      if (v == target && net.pore_centre[p].x() > pk.position[target].x()) pressure[p] = 1000.0;
  std::vector<Vec3> force;
  pressure_forces(net, pressure, force);
  EXPECT_LT(force[target].x(), 0.0);
  // Bounded by pressure × cross-section
  EXPECT_LT(force[target].norm(), 1000.0 * kPi * pk.radius[target] * pk.radius[target] * (1 + 1e-9));
}

TEST(PoreNetwork, ThroatsAndAdjacencyAreConsistent) {
  const auto& net = network();
  ASSERT_GT(net.n_pores(), 0);
  ASSERT_EQ(net.pore_throat_offset.size(), static_cast<std::size_t>(net.n_pores() + 1));
  EXPECT_LE(2 * net.n_throats(), 4 * net.n_pores());
  for (std::int32_t p = 0; p < net.n_pores(); ++p) {
    EXPECT_LE(net.throats_of(p).size(), 4u);
    for (const auto t : net.throats_of(p)) {
      EXPECT_TRUE(net.throat_pores[t][0] == p || net.throat_pores[t][1] == p);
      EXPECT_NE(net.other_pore(t, p), p);
    }
  }
  for (std::int32_t t = 0; t < net.n_throats(); ++t) {
    // The three throat vertices are shared by both pores
    for (const auto v : net.throat_vertex[t])
      for (const auto p : net.throat_pores[t]) {
        const auto& pv = net.pore_vertex[p];
        EXPECT_TRUE(std::find(pv.begin(), pv.end(), v) != pv.end());
      }
    // Normal from pore 0 to pore 1, unit; length between centres
    const Vec3 d = net.pore_centre[net.throat_pores[t][1]] - net.pore_centre[net.throat_pores[t][0]];
    EXPECT_NEAR(net.throat_normal[t].norm(), 1.0, 1e-12);
    EXPECT_GT(net.throat_normal[t].dot(d), 0.0);
    EXPECT_NEAR(net.throat_length[t], d.norm(), 1e-15);
  }
}

TEST(PoreNetwork, RadiiAreFiniteAndEntryRadiusBelowInscribed) {
  const auto& net = network();
  std::int64_t open = 0;
  for (std::int32_t t = 0; t < net.n_throats(); ++t) {
    ASSERT_TRUE(std::isfinite(net.throat_entry_radius[t]) && std::isfinite(net.throat_radius[t]));
    ASSERT_TRUE(std::isfinite(net.throat_area[t]));
    EXPECT_GE(net.throat_entry_radius[t], 0.0);
    EXPECT_LE(net.throat_entry_radius[t], net.throat_radius[t] * (1 + 1e-9));
    EXPECT_GE(net.throat_area[t], 0.0);
    open += net.throat_entry_radius[t] > 0.0;
  }
  EXPECT_GT(open, net.n_throats() * 9 / 10);  // a loose non-overlapping packing: nearly all open
  for (std::int32_t p = 0; p < net.n_pores(); ++p) {
    ASSERT_TRUE(std::isfinite(net.pore_radius[p]) && std::isfinite(net.pore_volume[p]));
    EXPECT_GE(net.pore_radius[p], 0.0);
  }
  // The body of an interior pore is at least as wide as its throats' inscribed circles, mostly
  std::int64_t wider = 0, total = 0;
  for (std::int32_t t = 0; t < net.n_throats(); ++t)
    for (const auto p : net.throat_pores[t])
      if (net.pore_faces[p] == 0) { ++total; wider += net.pore_radius[p] >= net.throat_radius[t] * (1 - 1e-9); }
  EXPECT_GT(wider, total * 9 / 10);
}

TEST(PoreNetwork, BoundaryPoresTouchTheirFaces) {
  const auto& net = network();
  std::array<int, 6> count{};
  for (std::int32_t p = 0; p < net.n_pores(); ++p) {
    std::uint8_t mask = 0;
    for (const auto v : net.pore_vertex[p]) if (is_face_vertex(v)) mask |= face_bit(face_of_vertex(v));
    EXPECT_EQ(mask, net.pore_faces[p]);
    for (int f = 0; f < 6; ++f) count[f] += (mask & face_bit(f)) != 0;
  }
  for (int f = 0; f < 6; ++f) EXPECT_GT(count[f], 10) << "face " << f;
}

TEST(PoreNetwork, LocateFindsEachPoreFromItsCentre) {
  const auto& net = network();
  std::int64_t interior = 0, interior_ok = 0, boundary = 0, boundary_ok = 0;
  for (std::int32_t p = 0; p < net.n_pores(); ++p) {
    const bool ok = locate_pore(net, net.pore_centre[p]) == p;
    if (net.pore_faces[p] == 0) { ++interior; interior_ok += ok; } else { ++boundary; boundary_ok += ok; }
  }
  EXPECT_EQ(interior_ok, interior);
  EXPECT_GT(boundary_ok, boundary * 99 / 100);  // boundary centres: limit prism vs. finite CGAL cell
  EXPECT_EQ(locate_pore(net, Vec3(1.0, 1.0, 1.0)), -1);  // far outside the closed box
}

TEST(PoreNetwork, DeterministicAndIndependentOfThreading) {
  const auto& pk = packing();
  PoreNetworkSettings serial;
  serial.parallel_geometry = false;
  const auto a = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi, serial);
  const auto& b = network();
  ASSERT_EQ(a.n_pores(), b.n_pores());
  ASSERT_EQ(a.n_throats(), b.n_throats());
  EXPECT_EQ(a.pore_vertex, b.pore_vertex);
  EXPECT_EQ(a.pore_volume, b.pore_volume);
  EXPECT_EQ(a.pore_radius, b.pore_radius);
  EXPECT_EQ(a.throat_pores, b.throat_pores);
  EXPECT_EQ(a.throat_entry_radius, b.throat_entry_radius);
  EXPECT_EQ(a.throat_area, b.throat_area);
}

// A build without throat radii (fluid forces only) has exactly the full build's mesh,
// geometry and force factors, and marks its radii as missing.
TEST(PoreNetwork, BuildWithoutThroatRadiiKeepsEveryForceFactorAndMarksTheRadiiMissing) {
  const auto& pk = packing();
  PoreNetworkSettings forces_only;
  forces_only.compute_throat_radii = false;
  const auto a = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi, forces_only);
  const auto& b = network();
  ASSERT_EQ(a.n_pores(), b.n_pores());
  ASSERT_EQ(a.n_throats(), b.n_throats());
  EXPECT_TRUE(b.has_throat_radii);
  EXPECT_FALSE(a.has_throat_radii);
  EXPECT_EQ(a.pore_vertex, b.pore_vertex);
  EXPECT_EQ(a.pore_volume, b.pore_volume);
  EXPECT_EQ(a.pore_radius, b.pore_radius);
  EXPECT_EQ(a.throat_pores, b.throat_pores);
  EXPECT_EQ(a.throat_area, b.throat_area);
  EXPECT_EQ(a.throat_normal, b.throat_normal);
  EXPECT_EQ(a.throat_meniscus_area, b.throat_meniscus_area);
  EXPECT_EQ(a.pore_wall_area, b.pore_wall_area);
  for (std::int32_t p = 0; p < a.n_pores(); ++p)
    for (int v = 0; v < 4; ++v) EXPECT_EQ(a.pore_force_factor[p][v], b.pore_force_factor[p][v]);
  for (std::int32_t t = 0; t < a.n_throats(); ++t) {
    EXPECT_TRUE(std::isnan(a.throat_radius[t]));
    EXPECT_TRUE(std::isnan(a.throat_entry_radius[t]));
  }
}

TEST(PoreNetwork, HiddenSphereIsReportedAndGetsNoForce) {
  // A small sphere deep inside a big one has no power cell
  std::vector<Vec3> pos = {Vec3(0.5, 0.5, 0.5), Vec3(0.52, 0.5, 0.5), Vec3(0.2, 0.2, 0.2), Vec3(0.8, 0.8, 0.8),
                           Vec3(0.2, 0.8, 0.3), Vec3(0.8, 0.2, 0.7)};
  std::vector<double> rad = {0.2, 0.05, 0.1, 0.1, 0.1, 0.1};
  const auto net = build_pore_network(pos, rad, Vec3::Zero(), Vec3::Ones());
  ASSERT_EQ(net.hidden_particles.size(), 1u);
  EXPECT_EQ(net.hidden_particles[0], 1);
  std::vector<Vec3> f;
  pressure_forces(net, std::vector<double>(net.n_pores(), 1.0), f);
  EXPECT_EQ(f[1], Vec3::Zero());
}

TEST(PoreNetwork, RejectsBadInputWithClearErrors) {
  auto expect_error = [](auto&& call, const std::string& needle) {
    try {
      call();
      ADD_FAILURE() << "no error for " << needle;
    } catch (const drilos::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const Vec3 lo = Vec3::Zero(), hi = Vec3::Ones();
  expect_error([&] { build_pore_network({}, {}, lo, hi); }, "empty packing");
  expect_error([&] { build_pore_network({Vec3(0.5, 0.5, 0.5)}, {0.1, 0.2}, lo, hi); }, "one radius per position");
  expect_error([&] { build_pore_network({Vec3(0.5, 0.5, 0.5)}, {-0.1}, lo, hi); }, "radius");
  expect_error([&] { build_pore_network({Vec3(0.5, 0.5, 1.5)}, {0.1}, lo, hi); }, "inside the box");
  expect_error([&] { build_pore_network({Vec3(0.5, 0.5, 0.5)}, {0.1}, hi, lo); }, "box_hi > box_lo");
  expect_error([&] { build_pore_network({Vec3(0.5, 0.5, 0.5)}, {std::nan("")}, lo, hi); }, "radius");
}

TEST(ThroatRadiusClasses, FollowThePaperBounds) {
  const auto& net = network();
  std::vector<double> r(net.n_throats(), 0.0);
  // Hand-picked radii on both sides of each bound, on interior throats
  const std::vector<double> values = {2e-4, 1.0001e-4, 1e-4, 5e-5, 1e-5, 2e-6, 1.3e-6, 1e-7, 0.0, -1.0};
  const std::array<int, 10> expected_class = {0, 0, 1, 1, 2, 2, 3, 3, -1, -1};
  std::array<std::int64_t, 4> expected{};
  std::size_t k = 0;
  for (std::int32_t t = 0; t < net.n_throats() && k < values.size(); ++t) {
    const auto& v = net.throat_vertex[t];
    if (is_face_vertex(v[0]) || is_face_vertex(v[1]) || is_face_vertex(v[2])) continue;
    r[t] = values[k];
    if (expected_class[k] >= 0) ++expected[expected_class[k]];
    ++k;
  }
  const auto c = throat_radius_classes(net, r);
  EXPECT_EQ(c.count, expected);
  EXPECT_EQ(c.total, 8);
  EXPECT_DOUBLE_EQ(c.fraction[0] + c.fraction[1] + c.fraction[2] + c.fraction[3], 1.0);
}

// Forces-only networks without pore sizes: every force input bit-identical to a full build,
// volumes and body radii NaN, and invasion and saturation refuse them.
TEST(PoreNetwork, BuildWithoutPoreSizesKeepsEveryForceInputAndRefusesInvasion) {
  const auto& pk = packing();
  PoreNetworkSettings lean;
  lean.compute_throat_radii = false;
  lean.compute_pore_sizes = false;
  PoreNetworkSettings radii_only;
  radii_only.compute_throat_radii = false;
  const auto a = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi, lean);
  const auto b = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi, radii_only);
  EXPECT_FALSE(a.has_pore_sizes);
  EXPECT_TRUE(b.has_pore_sizes);
  ASSERT_EQ(a.n_pores(), b.n_pores());
  EXPECT_EQ(a.pore_centre, b.pore_centre);
  EXPECT_EQ(a.pore_faces, b.pore_faces);
  EXPECT_EQ(a.pore_wall_area, b.pore_wall_area);
  EXPECT_EQ(a.throat_normal, b.throat_normal);
  EXPECT_EQ(a.throat_area, b.throat_area);
  EXPECT_EQ(a.throat_length, b.throat_length);
  EXPECT_EQ(a.throat_meniscus_area, b.throat_meniscus_area);
  for (std::int32_t p = 0; p < a.n_pores(); ++p) {
    EXPECT_TRUE(std::isnan(a.pore_volume[p]));
    EXPECT_TRUE(std::isnan(a.pore_radius[p]));
    for (int v = 0; v < 4; ++v) EXPECT_EQ(a.pore_force_factor[p][v], b.pore_force_factor[p][v]);
  }
  const DrainageSettings s;
  auto st = saturated_state(b, s);
  const auto st_a = transfer_state(b, st, a, s);
  std::vector<Vec3> fa, fb;
  fluid_forces(a, st_a, fa);
  fluid_forces(b, transfer_state(b, st, b, s), fb);
  EXPECT_EQ(fa, fb);
  PoreNetwork c = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  c.has_pore_sizes = false;
  auto st_c = saturated_state(c, s);
  try {
    invade(c, st_c, 2000.0, s);
    ADD_FAILURE() << "invade accepted a network without pore sizes";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("compute_pore_sizes"), std::string::npos) << e.what();
  }
  try {
    saturation(c, st_c, s);
    ADD_FAILURE() << "saturation accepted a network without pore volumes";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("compute_pore_sizes"), std::string::npos) << e.what();
  }
}
