// Observables on real pore networks (regular triangulation of random sphere packings,
// pore_network.hpp): cross-checks with the pore module and physical monotonicity laws.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "../../support/random_packing.hpp"
#include "drilos/core/drainage.hpp"
#include "drilos/core/observables.hpp"

using namespace drilos::core;
using drilos::test::rsa_packing;

namespace {
const drilos::test::RsaPacking& packing() {
  static const auto pk = rsa_packing(400, 40e-6, 120e-6, 0.30, 42, 1);
  return pk;
}
const PoreNetwork& network() {
  static const PoreNetwork net =
      build_pore_network(packing().position, packing().radius, packing().box_lo, packing().box_hi);
  return net;
}
}  // namespace

TEST(NetworkObservables, PoreVolumesAndClippedSpheresGiveTheSamePorosity) {
  // Two independent computations of the void: Σ pore volumes (triangulation) and the box
  // minus the clipped sphere volumes
  const auto& pk = packing();
  const auto& net = network();
  double sum = 0.0;
  for (double v : net.pore_volume) sum += v;
  const auto por = porosity_in_box(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  EXPECT_NEAR(sum / por.box_volume, por.porosity, 5e-3 * por.porosity);
  // RSA sized for a solid fraction of 0.30 with whole spheres; the parts outside the walls
  // are clipped, so the box porosity is above 0.70
  EXPECT_GT(por.porosity, 0.70);
}

TEST(NetworkObservables, SaturatedPermeabilityConservesMassIsIsotropicAndKozenyCarmanSized) {
  const auto& net = network();
  const FlowGraph g = flow_graph_of(net);
  validate(g);
  const std::vector<std::uint8_t> water(g.n_pores(), 1);
  PermeabilityWorkspaceHandle ws;
  double k[3];
  for (int axis = 0; axis < 3; ++axis) {
    const auto f = directional_permeability(g, water, axis, net.box_lo, net.box_hi, {}, ws);
    ASSERT_TRUE(f.percolating);
    EXPECT_LT(f.imbalance, 1e-10) << "axis " << axis;
    const auto fg = directional_permeability(g, water, axis, net.box_lo, net.box_hi,
                                             {.solver = FlowSolver::kConjugateGradient}, ws);
    EXPECT_NEAR(fg.permeability, f.permeability, 1e-7 * f.permeability);
    k[axis] = f.permeability;
  }
  // A random packing: the three directions within a factor 1.5 of each other
  const double kmax = std::max({k[0], k[1], k[2]}), kmin = std::min({k[0], k[1], k[2]});
  EXPECT_LT(kmax / kmin, 1.5);
  // Kozeny–Carman, k = φ³ d² / (180 (1 − φ)²) with d the mean diameter: same order
  const double phi = 0.70, d = 2 * 80e-6;
  const double k_kc = phi * phi * phi * d * d / (180 * (1 - phi) * (1 - phi));
  std::printf("k = %.3e %.3e %.3e m², Kozeny-Carman %.3e m²\n", k[0], k[1], k[2], k_kc);
  EXPECT_GT(kmin, k_kc / 10);
  EXPECT_LT(kmax, k_kc * 10);
}

TEST(NetworkObservables, WaterPermeabilityNeverIncreasesDuringDrainage) {
  // Rayleigh monotonicity: draining pores removes conductors, so k of the water network
  // cannot grow with pc on a rigid network; the water-path tortuosity cannot shrink below
  // the all-pore one
  const auto& net = network();
  const FlowGraph g = flow_graph_of(net);
  DrainageSettings ds;
  DrainageState st = saturated_state(net, ds);
  PermeabilityWorkspaceHandle ws;
  TortuosityWorkspace tw;
  const auto all = geometric_tortuosity(g, {}, 2, net.box_lo, net.box_hi, tw);
  ASSERT_TRUE(all.connected);
  EXPECT_GE(all.tortuosity, 1.0);
  EXPECT_LT(all.tortuosity, 2.0);
  double k_prev = 1e300;
  int n_steps_drained = 0;
  for (double pc = 200.0; pc <= 6000.0; pc += 200.0) {
    const auto rep = invade(net, st, pc, ds);
    n_steps_drained += rep.n_invaded > 0;
    const auto f = directional_permeability(g, st.phase, 0, net.box_lo, net.box_hi, {}, ws);
    EXPECT_LE(f.permeability, k_prev * (1 + 1e-12)) << "pc " << pc;
    k_prev = f.permeability;
    const auto tr = geometric_tortuosity(g, st.phase, 2, net.box_lo, net.box_hi, tw);
    if (tr.connected) {
      EXPECT_GE(tr.tortuosity, all.tortuosity - 1e-12);
    }
  }
  EXPECT_GT(n_steps_drained, 2);  // the sweep did drain the network
}

TEST(NetworkObservables, ThroatClassesAgreeWithThePoreModule) {
  const auto& net = network();
  const auto d = throat_distribution(net.throat_radius);
  const auto c = throat_radius_classes(net, net.throat_radius, /*interior_only=*/false);
  EXPECT_EQ(d.n_open, c.total);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(d.class_count[k], c.count[k]) << "P" << k + 1;
  EXPECT_EQ(d.n_open + d.n_closed, net.n_throats());
}
