// A pore network moved with its grains (move_pore_network): the kept cells get the geometry of
// the new positions, the same as a build of those cells would give, and are refused when they
// no longer tile the box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include <Eigen/Geometry>

#include "../../support/random_packing.hpp"
#include "drilos/base/error.hpp"
#include "drilos/core/drainage.hpp"
#include "drilos/core/pore_network.hpp"

using namespace drilos::core;
using drilos::test::rsa_packing;

namespace {
constexpr double kPi = std::numbers::pi;

const drilos::test::RsaPacking& packing() {
  static const auto pk = rsa_packing(400, 40e-6, 120e-6, 0.30, 42, 1);
  return pk;
}
PoreNetwork built() { return build_pore_network(packing().position, packing().radius, packing().box_lo, packing().box_hi); }

// Every field the fluid forces read, bit for bit.
void expect_same_force_geometry(const PoreNetwork& a, const PoreNetwork& b) {
  ASSERT_EQ(a.pore_vertex, b.pore_vertex);
  ASSERT_EQ(a.throat_pores, b.throat_pores);
  EXPECT_EQ(a.pore_centre, b.pore_centre);
  EXPECT_EQ(a.pore_wall_area, b.pore_wall_area);
  EXPECT_EQ(a.pore_faces, b.pore_faces);
  EXPECT_EQ(a.throat_area, b.throat_area);
  EXPECT_EQ(a.throat_normal, b.throat_normal);
  EXPECT_EQ(a.throat_length, b.throat_length);
  EXPECT_EQ(a.throat_sector_area, b.throat_sector_area);
  EXPECT_EQ(a.throat_meniscus_area, b.throat_meniscus_area);
  ASSERT_EQ(a.pore_force_factor.size(), b.pore_force_factor.size());
  for (std::size_t p = 0; p < a.pore_force_factor.size(); ++p)
    for (int v = 0; v < 4; ++v) EXPECT_EQ(a.pore_force_factor[p][v], b.pore_force_factor[p][v]) << "pore " << p;
}

// Grains at least 3 mean radii from every face (their pores have no face vertex).
std::vector<std::size_t> interior_grains(std::size_t count) {
  const auto& pk = packing();
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < pk.radius.size() && out.size() < count; ++i) {
    bool inside = true;
    for (int a = 0; a < 3; ++a)
      inside &= pk.position[i][a] - pk.box_lo[a] > 240e-6 && pk.box_hi[a] - pk.position[i][a] > 240e-6;
    if (inside) out.push_back(i);
  }
  return out;
}

// Uniform pressure: zero net force on every sphere (each facet's sectors enter both its cells
// with opposite normals) and P × area on each face.
void expect_uniform_pressure_balanced(const PoreNetwork& net, const std::vector<double>& radius, const Vec3& lo,
                                      const Vec3& hi) {
  const double P = 250.0;
  std::vector<double> pressure(static_cast<std::size_t>(net.n_pores()), P);
  std::vector<Vec3> force;
  std::array<Vec3, 6> wall{};
  pressure_forces(net, pressure, force, &wall);
  for (std::size_t i = 0; i < force.size(); ++i)
    EXPECT_LT(force[i].norm() / (P * kPi * radius[i] * radius[i]), 1e-9) << "particle " << i;
  const Vec3 size = hi - lo;
  for (int f = 0; f < 6; ++f) {
    const double expected = P * size.prod() / size[f / 2];
    EXPECT_NEAR(wall[f].norm(), expected, 1e-9 * expected) << "face " << f;
  }
}
}  // namespace

TEST(MovedPoreNetwork, RecomputedInPlaceAtTheSamePositionsItIsTheBuildBitForBit) {
  const auto& pk = packing();
  const PoreNetwork ref = built();
  PoreNetwork net = ref;
  const std::vector<std::uint8_t> all(pk.radius.size(), 1);
  ASSERT_TRUE(move_pore_network(net, pk.position, pk.radius, pk.box_lo, pk.box_hi, all));
  expect_same_force_geometry(net, ref);
  EXPECT_TRUE(net.moved);
  EXPECT_FALSE(net.has_pore_sizes);    // the sizes of no position: refused by the invasion
  EXPECT_FALSE(net.has_throat_radii);
  EXPECT_TRUE(std::all_of(net.pore_volume.begin(), net.pore_volume.end(), [](double v) { return std::isnan(v); }));
  DrainageSettings ds;
  auto st = saturated_state(ref, ds);
  EXPECT_THROW(invade(net, st, 1000.0, ds), drilos::Error);
}

TEST(MovedPoreNetwork, ARigidTranslationCarriesEveryForceFactorAndShiftsEveryCentre) {
  // The whole packing and its box moved by a third of a mean diameter: the same cells, the
  // same areas, normals and force factors (to round-off), every centre shifted by d; and the
  // same as a fresh build at the translated positions.
  const auto& pk = packing();
  const Vec3 d(27e-6, -19e-6, 41e-6);
  std::vector<Vec3> x = pk.position;
  for (auto& p : x) p += d;
  const Vec3 lo = pk.box_lo + d, hi = pk.box_hi + d;
  const PoreNetwork ref = built();
  PoreNetwork net = ref;
  ASSERT_TRUE(move_pore_network(net, x, pk.radius, lo, hi, std::vector<std::uint8_t>(x.size(), 1)));
  const PoreNetwork fresh = build_pore_network(x, pk.radius, lo, hi);
  ASSERT_EQ(fresh.pore_vertex, net.pore_vertex);  // translation leaves the regular triangulation as it is
  const double L = (pk.box_hi - pk.box_lo).maxCoeff();
  for (std::int32_t p = 0; p < net.n_pores(); ++p) {
    EXPECT_LT((net.pore_centre[p] - ref.pore_centre[p] - d).norm(), 1e-12 * L) << "pore " << p;
    EXPECT_LT((net.pore_centre[p] - fresh.pore_centre[p]).norm(), 1e-12 * L) << "pore " << p;
    for (int v = 0; v < 4; ++v) {
      const double scale = 1e-9 * (ref.pore_force_factor[p][v].norm() + 1e-12 * L * L);
      EXPECT_LT((net.pore_force_factor[p][v] - ref.pore_force_factor[p][v]).norm(), scale) << "pore " << p;
      EXPECT_LT((net.pore_force_factor[p][v] - fresh.pore_force_factor[p][v]).norm(), scale) << "pore " << p;
    }
  }
  for (std::int32_t t = 0; t < net.n_throats(); ++t) {
    EXPECT_NEAR(net.throat_area[t], ref.throat_area[t], 1e-9 * ref.throat_area[t] + 1e-15 * L * L) << "throat " << t;
    EXPECT_NEAR(net.throat_normal[t].dot(ref.throat_normal[t]), 1.0, 1e-9) << "throat " << t;
  }
  expect_uniform_pressure_balanced(net, pk.radius, lo, hi);
}

TEST(MovedPoreNetwork, OnlyThePoresOfFlaggedGrainsChangeAsIfEveryGrainWereFlagged) {
  // Five interior grains moved by 0.05 R: flagging them alone gives, bit for bit, the network
  // of flagging all 400; pores without one of them keep their geometry; forces stay balanced.
  const auto& pk = packing();
  const auto grains = interior_grains(5);
  ASSERT_EQ(grains.size(), 5u);
  std::vector<Vec3> x = pk.position;
  std::vector<std::uint8_t> moved(x.size(), 0);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  for (const auto i : grains) {
    const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
    x[i] += 0.05 * pk.radius[i] * dir;
    moved[i] = 1;
  }
  const PoreNetwork ref = built();
  PoreNetwork local = ref, all = ref;
  ASSERT_TRUE(move_pore_network(local, x, pk.radius, pk.box_lo, pk.box_hi, moved));
  ASSERT_TRUE(move_pore_network(all, x, pk.radius, pk.box_lo, pk.box_hi, std::vector<std::uint8_t>(x.size(), 1)));
  expect_same_force_geometry(local, all);
  std::int32_t changed = 0;
  for (std::int32_t p = 0; p < ref.n_pores(); ++p) {
    bool touches = false;
    for (const auto v : ref.pore_vertex[p]) touches |= v >= 0 && moved[v];
    if (touches) {
      changed += local.pore_centre[p] != ref.pore_centre[p];
    } else {
      EXPECT_EQ(local.pore_centre[p], ref.pore_centre[p]) << "pore " << p;
      for (int v = 0; v < 4; ++v) EXPECT_EQ(local.pore_force_factor[p][v], ref.pore_force_factor[p][v]);
    }
  }
  EXPECT_GT(changed, 5 * 10);  // each grain is a vertex of some 20–40 cells
  expect_uniform_pressure_balanced(local, pk.radius, pk.box_lo, pk.box_hi);
}

TEST(MovedPoreNetwork, AWallThatMovesRecomputesItsPoresAndTheirAreas) {
  // The top face lowered by 0.1 mean radius (a membrane closing in): its pores' wall areas
  // still tile the face, and a uniform pressure pushes it with P × its new area.
  const auto& pk = packing();
  Vec3 hi = pk.box_hi;
  double top = 0.0;
  for (std::size_t i = 0; i < pk.radius.size(); ++i) top = std::max(top, pk.position[i].z());
  hi.z() = std::max(top, hi.z() - 8e-6);
  ASSERT_LT(hi.z(), pk.box_hi.z());
  PoreNetwork net = built();
  ASSERT_TRUE(move_pore_network(net, pk.position, pk.radius, pk.box_lo, hi, std::vector<std::uint8_t>(pk.radius.size(), 0)));
  EXPECT_EQ(net.box_hi, hi);
  expect_uniform_pressure_balanced(net, pk.radius, pk.box_lo, hi);
}

TEST(MovedPoreNetwork, ACellTurnedOverOrAGrainOutsideTheBoxIsRefusedAndTheNetworkLeftAsItWas) {
  const auto& pk = packing();
  const PoreNetwork ref = built();
  // Two grains of one interior cell swapped: that cell (and its neighbours) turn over
  std::int32_t a = -1, b = -1;
  for (std::int32_t p = 0; p < ref.n_pores() && a < 0; ++p) {
    const auto& v = ref.pore_vertex[p];
    if (v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[3] >= 0) { a = v[0]; b = v[1]; }
  }
  ASSERT_GE(a, 0);
  std::vector<Vec3> x = pk.position;
  std::swap(x[a], x[b]);
  std::vector<std::uint8_t> moved(x.size(), 0);
  moved[a] = moved[b] = 1;
  PoreNetwork net = ref;
  EXPECT_FALSE(move_pore_network(net, x, pk.radius, pk.box_lo, pk.box_hi, moved));
  expect_same_force_geometry(net, ref);
  EXPECT_FALSE(net.moved);
  EXPECT_TRUE(net.has_pore_sizes);
  // A grain pushed through the bottom face
  x = pk.position;
  x[a].z() = pk.box_lo.z() - 1e-6;
  std::fill(moved.begin(), moved.end(), 0);
  moved[a] = 1;
  EXPECT_FALSE(move_pore_network(net, x, pk.radius, pk.box_lo, pk.box_hi, moved));
  expect_same_force_geometry(net, ref);
  // Sizes that are not the network's: a named error
  x.pop_back();
  try {
    move_pore_network(net, x, pk.radius, pk.box_lo, pk.box_hi, moved);
    FAIL() << "no error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("move_pore_network"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("399 positions"), std::string::npos) << e.what();
  }
}

TEST(MovedPoreNetwork, APhaseTransferGivesEachPoreOfTheSameFourGrainsItsPhase) {
  // A moved network's cells are those of its build, its geometry that of the new positions:
  // a transfer to a fresh build gives each new pore with the same vertices that pore's phase
  // (a walk in the build's triangulation could end elsewhere), and locates the others.
  const auto& pk = packing();
  const auto grains = interior_grains(20);
  std::vector<Vec3> x = pk.position;
  std::vector<std::uint8_t> moved(x.size(), 0);
  for (const auto i : grains) {
    x[i] += 0.15 * pk.radius[i] * Vec3(0.6, -0.48, 0.64);
    moved[i] = 1;
  }
  PoreNetwork net = built();
  ASSERT_TRUE(move_pore_network(net, x, pk.radius, pk.box_lo, pk.box_hi, moved));
  DrainageSettings ds;
  DrainageState st = saturated_state(built(), ds);
  for (std::size_t p = 0; p < st.phase.size(); ++p) st.phase[p] = (p * 2654435761u >> 7) % 3 == 0 ? kAir : kWater;
  const PoreNetwork fresh = build_pore_network(x, pk.radius, pk.box_lo, pk.box_hi);
  const auto phase = transfer_phases(net, st, fresh);
  auto key = [](std::array<std::int32_t, 4> v) { std::sort(v.begin(), v.end()); return v; };
  std::map<std::array<std::int32_t, 4>, std::int32_t> old_pore;
  for (std::int32_t p = 0; p < net.n_pores(); ++p) old_pore[key(net.pore_vertex[p])] = p;
  std::int32_t same = 0, other = 0;
  for (std::int32_t q = 0; q < fresh.n_pores(); ++q) {
    const auto it = old_pore.find(key(fresh.pore_vertex[q]));
    if (it == old_pore.end()) { ++other; continue; }
    ++same;
    EXPECT_EQ(phase[q], st.phase[it->second]) << "pore " << q;
  }
  EXPECT_GT(same, fresh.n_pores() * 9 / 10);
  EXPECT_GT(other, 0);  // moves of 0.15 R flip some cells: the walk serves those
}

TEST(MovedPoreNetwork, ASliverTurnedOverWithinTheToleranceIsKeptAndStillBalanced) {
  // The flattest interior cell of the packing (four nearly co-spherical centres): one vertex
  // pushed through the plane of the other three until 6V = −0.5 × tolerance × L³. Kept
  // (counted as turned) with a tolerance of 0.01, refused with the default (none); a uniform pressure
  // still gives no net force on any grain.
  const auto& pk = packing();
  const PoreNetwork ref = built();
  std::int32_t flat = -1;
  double flat_rel = 1.0;
  for (std::int32_t p = 0; p < ref.n_pores(); ++p) {
    const auto& v = ref.pore_vertex[p];
    if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[3] < 0) continue;
    const Vec3 &a = pk.position[v[0]], &b = pk.position[v[1]], &c = pk.position[v[2]], &d = pk.position[v[3]];
    double L = 0.0;
    for (const Vec3& e : {Vec3(b - a), Vec3(c - a), Vec3(d - a), Vec3(c - b), Vec3(d - b), Vec3(d - c)}) L = std::max(L, e.norm());
    const double rel = (b - a).dot((c - a).cross(d - a)) / (L * L * L);
    ASSERT_GT(rel, 0.0) << "pore " << p;  // CGAL's cells are positively oriented
    if (rel < flat_rel) { flat_rel = rel; flat = p; }
  }
  ASSERT_GE(flat, 0);
  ASSERT_LT(flat_rel, 0.05);  // a sliver
  const auto v = ref.pore_vertex[flat];
  const Vec3 &a = pk.position[v[0]], &b = pk.position[v[1]], &c = pk.position[v[2]];
  const Vec3 n = (b - a).cross(c - a).normalized();  // d lies on its positive side
  std::vector<Vec3> x = pk.position;
  double L = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) L = std::max(L, (pk.position[v[i]] - pk.position[v[j]]).norm());
  PoreNetworkSettings tolerant;
  tolerant.move_flip_tolerance = 1e-2;
  const double tol = tolerant.move_flip_tolerance;
  // 6V = |(b−a)×(c−a)| × height of d: choose the height that gives −tol/2 × L³
  const double area2 = (b - a).cross(c - a).norm();
  const double h = (x[v[3]] - a).dot(n), h_new = -0.5 * tol * L * L * L / area2;
  x[v[3]] += (h_new - h) * n;
  std::vector<std::uint8_t> moved(x.size(), 0);
  moved[v[3]] = 1;
  PoreNetwork refused = ref;  // the default: no cell may turn over
  EXPECT_FALSE(move_pore_network(refused, x, pk.radius, pk.box_lo, pk.box_hi, moved));
  PoreNetwork kept = ref;
  ASSERT_TRUE(move_pore_network(kept, x, pk.radius, pk.box_lo, pk.box_hi, moved, tolerant));
  EXPECT_GE(kept.n_turned_cells, 1);
  expect_uniform_pressure_balanced(kept, pk.radius, pk.box_lo, pk.box_hi);
  // Pushed three times as far, beyond the tolerance: refused
  x[v[3]] += 2.0 * h_new * n;
  PoreNetwork far = ref;
  EXPECT_FALSE(move_pore_network(far, x, pk.radius, pk.box_lo, pk.box_hi, moved, tolerant));
}

TEST(FluidForceFieldAfterMoves, EqualsAFreshEvaluationOfTheMovedNetworkBitForBit) {
  // Pores drained by height with some trapped water (menisci on many throats); then five
  // rounds of a few grains moved (interior grains and, in the last rounds, grains next to
  // the bottom face, whose pores push a wall) and the top face lowered once. After each
  // round the field updated from the move's changes equals fluid_forces() of the moved
  // network, particle by particle and face by face, bit for bit; and the moved grains'
  // forces did change (the update is not a copy of the old field).
  const auto& pk = packing();
  PoreNetwork net = built();
  DrainageSettings ds;
  DrainageState st = saturated_state(net, ds);
  st.pc = 1500.0;
  const double z_mid = 0.5 * (pk.box_lo.z() + pk.box_hi.z());
  for (std::int32_t p = 0; p < net.n_pores(); ++p) {
    if (net.pore_centre[p].z() > z_mid) st.phase[p] = kAir;
    else if (p % 7 == 0) {
      st.trapped[p] = 1;
      st.trap_pc[p] = 900.0;
    }
  }
  FluidForceField field;
  field.assemble(net, st);
  std::vector<Vec3> ref;
  std::array<Vec3, 6> ref_wall{};
  fluid_forces(net, st, ref, &ref_wall);
  EXPECT_EQ(field.force(), ref);
  std::vector<Vec3> x = pk.position;
  Vec3 hi = pk.box_hi;
  std::vector<std::size_t> near_floor;
  for (std::size_t i = 0; i < x.size() && near_floor.size() < 4; ++i)
    if (x[i].z() - pk.box_lo.z() < 1.5 * pk.radius[i]) near_floor.push_back(i);
  ASSERT_EQ(near_floor.size(), 4u);
  const auto interior = interior_grains(40);
  ASSERT_EQ(interior.size(), 40u);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g;
  std::int64_t changed_forces = 0;
  for (int round = 0; round < 5; ++round) {
    std::vector<std::uint8_t> moved(x.size(), 0);
    std::vector<std::size_t> grains(interior.begin() + 8 * round, interior.begin() + 8 * round + 6);
    if (round >= 3) grains.push_back(near_floor[static_cast<std::size_t>(round - 3) * 2]);
    for (const auto i : grains) {
      x[i] += 0.03 * pk.radius[i] * Vec3(g(rng), g(rng), g(rng)).normalized();
      moved[i] = 1;
    }
    if (round == 2) {
      double top = 0.0;
      for (std::size_t i = 0; i < x.size(); ++i) top = std::max(top, x[i].z());
      hi.z() = std::max(top, hi.z() - 4e-6);
    }
    const std::vector<Vec3> before = field.force();
    PoreMoveChanges changes;
    ASSERT_TRUE(move_pore_network(net, x, pk.radius, pk.box_lo, hi, moved, {}, &changes)) << "round " << round;
    EXPECT_FALSE(changes.pores.empty());
    EXPECT_TRUE(std::is_sorted(changes.pores.begin(), changes.pores.end()));
    field.update(net, changes);
    fluid_forces(net, st, ref, &ref_wall);
    ASSERT_EQ(field.force().size(), ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) EXPECT_EQ(field.force()[i], ref[i]) << "round " << round << " particle " << i;
    for (int f = 0; f < 6; ++f) EXPECT_EQ(field.wall_force()[static_cast<std::size_t>(f)], ref_wall[static_cast<std::size_t>(f)]) << "face " << f;
    for (const auto i : grains) changed_forces += field.force()[i] != before[i];
  }
  EXPECT_GT(changed_forces, 20);  // of 32 moved grains: most sit in drained or mixed cells
}

TEST(FluidForceFieldAfterMoves, AnUpdateOnAnotherNetworkIsRefusedByName) {
  const PoreNetwork net = built();
  DrainageSettings ds;
  FluidForceField field;
  field.assemble(net, saturated_state(net, ds));
  PoreNetwork other = net;
  other.throat_radius.pop_back();
  try {
    field.update(other, PoreMoveChanges{});
    FAIL() << "no error";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("FluidForceField::update"), std::string::npos) << e.what();
  }
}
