// Phase transfer between meshes and the fluid forces of a drainage state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "../../support/random_packing.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "drilos/core/drainage.hpp"

using namespace drilos::core;

namespace {
const drilos::test::RsaPacking& packing() {
  static const auto pk = drilos::test::rsa_packing(400, 40e-6, 120e-6, 0.30, 21, 0);
  return pk;
}
// A drained state half way through the drainage
struct Drained {
  PoreNetwork net;
  DrainageState state;
};
Drained drained_to(double pc_max) {
  const auto& pk = packing();
  Drained d{build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi), {}};
  const DrainageSettings s;
  d.state = saturated_state(d.net, s);
  for (const double pc : s.pc_steps)
    if (pc <= pc_max) invade(d.net, d.state, pc, s);
  return d;
}
// The packing with every particle moved by up to `fraction` of its radius (within the box)
std::vector<Vec3> jittered(double fraction, std::uint64_t seed) {
  const auto& pk = packing();
  drilos::Rng rng(seed);
  auto moved = pk.position;
  for (std::size_t i = 0; i < moved.size(); ++i)
    for (int a = 0; a < 3; ++a)
      moved[i][a] = std::clamp(moved[i][a] + fraction * pk.radius[i] * rng.uniform(-1, 1), pk.box_lo[a], pk.box_hi[a]);
  return moved;
}
}  // namespace

TEST(PhaseTransfer, SameMeshKeepsEveryPhaseAndTrap) {
  const auto d = drained_to(1500.0);
  const DrainageSettings s;
  const double sw = saturation(d.net, d.state, s);
  ASSERT_GT(sw, 0.05);
  ASSERT_LT(sw, 0.95);
  const auto& pk = packing();
  const auto again = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  EXPECT_EQ(transfer_phases(d.net, d.state, again), d.state.phase);
  const auto st = transfer_state(d.net, d.state, again, s);
  EXPECT_EQ(st.phase, d.state.phase);
  EXPECT_EQ(st.trapped, d.state.trapped);
  EXPECT_EQ(st.trap_pc, d.state.trap_pc);
  EXPECT_DOUBLE_EQ(st.pc, d.state.pc);
}

TEST(PhaseTransfer, SmallParticleMotionKeepsTheSaturationAndTheReservoirs) {
  const auto d = drained_to(1500.0);
  const DrainageSettings s;
  const auto& pk = packing();
  // Move every particle by up to 2 % of its radius
  const auto moved = jittered(0.02, 4);
  const auto net2 = build_pore_network(moved, pk.radius, pk.box_lo, pk.box_hi);
  const auto st = transfer_state(d.net, d.state, net2, s);
  EXPECT_NEAR(saturation(net2, st, s), saturation(d.net, d.state, s), 0.03);
  // Each new pore has the phase of the old pore holding its centre (reservoirs excepted)
  std::int64_t same = 0, counted = 0;
  for (std::int32_t p = 0; p < net2.n_pores(); ++p) {
    if (net2.pore_faces[p] & s.air_faces) { EXPECT_EQ(st.phase[p], kAir); continue; }
    if (net2.pore_faces[p] & s.water_faces) { EXPECT_EQ(st.phase[p], kWater); continue; }
    const auto o = locate_pore(d.net, net2.pore_centre[p]);
    ASSERT_GE(o, 0);
    ++counted;
    same += st.phase[p] == d.state.phase[o];
  }
  EXPECT_EQ(same, counted);
  // Continuing the drainage on the new mesh still never raises the saturation
  auto st2 = st;
  double last = saturation(net2, st2, s);
  for (const double pc : {1550.0, 2000.0, 4000.0}) {
    const auto r = invade(net2, st2, pc, s);
    EXPECT_LE(r.saturation, last + 1e-15);
    last = r.saturation;
  }
}

// The transfer's batch location (walks from the old pore with the same four vertices where
// there is one, else from a vertex) finds the same old pore as a walk from CGAL's default
// start, for moves up to the rebuild trigger (0.1 R) and beyond, where few pores survive.
TEST(PhaseTransfer, EveryNewPoreTakesThePhaseOfTheOldPoreHoldingItsCentre) {
  const auto d = drained_to(1500.0);
  const auto& pk = packing();
  for (const double fraction : {0.0, 0.01, 0.1, 0.5}) {
    const auto moved = jittered(fraction, 21);
    const auto net2 = build_pore_network(moved, pk.radius, pk.box_lo, pk.box_hi);
    const auto phase = transfer_phases(d.net, d.state, net2);
    ASSERT_EQ(phase.size(), static_cast<std::size_t>(net2.n_pores()));
    std::int64_t air = 0;
    for (std::int32_t p = 0; p < net2.n_pores(); ++p) {
      const auto o = locate_pore(d.net, net2.pore_centre[p]);
      EXPECT_EQ(phase[p], o >= 0 ? d.state.phase[o] : static_cast<std::uint8_t>(kWater)) << "move " << fraction << " R, pore " << p;
      air += phase[p] == kAir;
    }
    EXPECT_GT(air, 0) << "move " << fraction << " R";
  }
}

// A rebuild for the fluid forces only (no throat radii, as during an equilibration) carries
// the same phases and gives the same forces as a full rebuild; invasion refuses it.
TEST(PhaseTransfer, ForcesOnlyRebuildGivesTheFullRebuildsPhasesAndForcesButCannotBeInvaded) {
  const auto d = drained_to(1500.0);
  const DrainageSettings s;
  const auto& pk = packing();
  const auto moved = jittered(0.05, 5);
  PoreNetworkSettings forces_only;
  forces_only.compute_throat_radii = false;
  const auto full = build_pore_network(moved, pk.radius, pk.box_lo, pk.box_hi);
  const auto lean = build_pore_network(moved, pk.radius, pk.box_lo, pk.box_hi, forces_only);
  auto st_full = transfer_state(d.net, d.state, full, s);
  auto st_lean = transfer_state(d.net, d.state, lean, s);
  EXPECT_EQ(st_full.phase, st_lean.phase);
  EXPECT_EQ(st_full.trapped, st_lean.trapped);
  std::vector<Vec3> f_full, f_lean;
  fluid_forces(full, st_full, f_full);
  fluid_forces(lean, st_lean, f_lean);
  ASSERT_EQ(f_full.size(), f_lean.size());
  for (std::size_t i = 0; i < f_full.size(); ++i) EXPECT_EQ(f_full[i], f_lean[i]) << "particle " << i;
  try {
    invade(lean, st_lean, 2000.0, s);
    ADD_FAILURE() << "invade accepted a network without entry radii";
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("compute_throat_radii"), std::string::npos) << e.what();
  }
}

TEST(FluidForces, AllWaterAtOnePressureGivesNoNetForce) {
  auto d = drained_to(0.0);
  std::fill(d.state.phase.begin(), d.state.phase.end(), kWater);
  std::fill(d.state.trapped.begin(), d.state.trapped.end(), 0);
  d.state.pc = 3000.0;
  std::vector<Vec3> f;
  fluid_forces(d.net, d.state, f);
  const auto& pk = packing();
  for (std::size_t i = 0; i < f.size(); ++i)
    EXPECT_LT(f[i].norm(), 1e-9 * 3000.0 * std::numbers::pi * pk.radius[i] * pk.radius[i]);
}

TEST(FluidForces, ParticlesAndWallsBalanceAcrossInteriorMenisci) {
  // An air bubble in the middle of the box, water at −pc around it: pressure and meniscus
  // forces on the grains and the walls must add up to zero (the fluids are in equilibrium)
  auto d = drained_to(0.0);
  const auto& pk = packing();
  const Vec3 mid = 0.5 * (pk.box_lo + pk.box_hi);
  const double R = 0.25 * (pk.box_hi - pk.box_lo).minCoeff();
  for (std::int32_t p = 0; p < d.net.n_pores(); ++p) {
    d.state.phase[p] = (d.net.pore_centre[p] - mid).norm() < R ? kAir : kWater;
    d.state.trapped[p] = 0;
  }
  d.state.pc = 2000.0;
  std::int64_t interfaces = 0;
  for (std::int32_t t = 0; t < d.net.n_throats(); ++t) {
    const auto [a, b] = d.net.throat_pores[t];
    if (d.state.phase[a] == d.state.phase[b]) continue;
    ++interfaces;
    for (const auto v : d.net.throat_vertex[t]) ASSERT_FALSE(is_face_vertex(v));
  }
  ASSERT_GT(interfaces, 20);
  std::vector<Vec3> f;
  std::array<Vec3, 6> wall{};
  fluid_forces(d.net, d.state, f, &wall);
  Vec3 total = Vec3::Zero();
  double scale = 0.0;
  for (const auto& fi : f) { total += fi; scale += fi.norm(); }
  for (const auto& w : wall) { total += w; scale += w.norm(); }
  EXPECT_LT(total.norm(), 1e-9 * scale);
  // The grains at the bubble's surface are pulled outwards, towards the water
  double radial = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec3 r = pk.position[i] - mid;
    if (std::abs(r.norm() - R) < 1.5e-4) radial += f[i].dot(r.normalized());
  }
  EXPECT_GT(radial, 0.0);
}
