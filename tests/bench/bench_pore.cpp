// Benchmark of core/pore + core/drainage (issue 3): rigid invasion of a ~1000-sphere dense
// polydisperse packing over 150 pc steps, time split into triangulation, pore geometry,
// throat geometry with MS-P entry pressures, invasion, fluid forces and phase transfer;
// the per-step re-meshing of the coupled loop (full rebuilds, and rebuilds for the fluid
// forces only, without throat radii, as during an equilibration) and the kept-cell moves that
// replace most of the latter (move_pore_network); triangulation of 10⁴ and 10⁵ spheres.
//   OMP_NUM_THREADS=1 build/release/tests/bench/bench_pore [n_big_max]
// Times are process CPU seconds (the work; robust on a shared machine) and wall seconds.
// Target (issue 3): the coupled 1000-sphere / 150-step / 1000-DEM-step run ≥ 10× faster than
// ~115 s, i.e. ≤ 11.5 s in total; the pore-network share should be a small part of that.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "../support/random_packing.hpp"
#include "drilos/core/drainage.hpp"

using namespace drilos::core;
using Clock = std::chrono::steady_clock;

namespace {
struct Timer {
  Clock::time_point wall0 = Clock::now();
  std::clock_t cpu0 = std::clock();
  double wall() const { return std::chrono::duration<double>(Clock::now() - wall0).count(); }
  double cpu() const { return static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC; }
};
struct Acc {
  double wall = 0, cpu = 0;
  void add(const Timer& t) { wall += t.wall(); cpu += t.cpu(); }
};
}  // namespace

int main(int argc, char** argv) {
  const long n_big_max = argc > 1 ? std::atol(argv[1]) : 100000;
  const int n_steps = 150;
  const double target_total_s = 115.0 / 10.0;

  // 6 × 6 × 7 FCC cells = 1008 spheres, radii 70–100 µm (shrunk touching radius, jittered)
  const double a = 2.0 * std::sqrt(2.0) * 100e-6;
  const auto pk = drilos::test::fcc_packing(6, 6, 7, a, 0.3, 1.0, 1);
  DrainageSettings s;
  s.pc_steps = DrainageSettings::default_pc_steps(50.0, 50.0 * n_steps, 50.0);

  // (a) Rigid invasion: one mesh, 150 steps
  Timer tb;
  const auto net = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
  Acc build;
  build.add(tb);
  auto st = saturated_state(net, s);
  Acc inv, frc;
  std::vector<Vec3> force;
  for (const double pc : s.pc_steps) {
    Timer t1;
    invade(net, st, pc, s);
    inv.add(t1);
    Timer t2;
    fluid_forces(net, st, force);
    frc.add(t2);
  }
  std::int64_t bisected = 0;
  for (std::int32_t t = 0; t < net.n_throats(); ++t)
    bisected += net.throat_entry_radius[t] > 0 && net.throat_entry_radius[t] < net.throat_radius[t];
  std::printf("packing: %zu spheres (FCC, radii 70-100 um), %d pores, %d throats (%lld with an interior MS-P root), "
              "final Sw %.4f at %.0f Pa\n",
              pk.radius.size(), net.n_pores(), net.n_throats(), static_cast<long long>(bisected), saturation(net, st, s),
              s.pc_steps.back());
  std::printf("(a) rigid invasion, %d pc steps                 CPU [s]   wall [s]\n", n_steps);
  std::printf("    mesh build once                        %8.4f  %8.4f\n", build.cpu, build.wall);
  std::printf("      of which triangulation (wall)                  %8.4f\n", net.timings.triangulation);
  std::printf("      of which pore geometry (wall)                  %8.4f\n", net.timings.pore_geometry);
  std::printf("      of which throats + MS-P entry (wall)           %8.4f\n", net.timings.throat_geometry);
  std::printf("    invasion, 150 steps                    %8.4f  %8.4f  (%.0f us/step CPU)\n", inv.cpu, inv.wall,
              1e6 * inv.cpu / n_steps);
  std::printf("    fluid forces, 150 steps                %8.4f  %8.4f  (%.0f us/step CPU)\n", frc.cpu, frc.wall,
              1e6 * frc.cpu / n_steps);
  std::printf("    total                                  %8.4f  %8.4f\n", build.cpu + inv.cpu + frc.cpu,
              build.wall + inv.wall + frc.wall);

  // (b) What the coupled loop adds per step: rebuild the mesh from moved particles and
  // transfer the phases; full rebuilds (after each equilibration) and rebuilds for the fluid
  // forces only (no throat radii, as during an equilibration), in two identical loops
  struct Remesh {
    Acc rebuild, transfer;
    double tri = 0, pore = 0, throat = 0;
  };
  auto remesh = [&](const PoreNetworkSettings& ns) {
    Remesh m;
    auto cur = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
    auto cst = saturated_state(cur, s);
    drilos::Rng rng(2);
    auto pos = pk.position;
    for (const double pc : s.pc_steps) {
      if (cur.has_throat_radii && cur.has_pore_sizes) invade(cur, cst, pc, s);
      // particles move a little between steps, as after a DEM equilibration
      for (std::size_t i = 0; i < pos.size(); ++i)
        for (int k = 0; k < 3; ++k)
          pos[i][k] = std::clamp(pos[i][k] + 1e-3 * pk.radius[i] * rng.uniform(-1, 1), pk.box_lo[k], pk.box_hi[k]);
      Timer t1;
      auto next = build_pore_network(pos, pk.radius, pk.box_lo, pk.box_hi, ns);
      m.rebuild.add(t1);
      m.tri += next.timings.triangulation;
      m.pore += next.timings.pore_geometry;
      m.throat += next.timings.throat_geometry;
      Timer t2;
      cst = transfer_state(cur, cst, next, s);
      m.transfer.add(t2);
      cur = std::move(next);
    }
    return m;
  };
  PoreNetworkSettings forces_only;
  forces_only.compute_throat_radii = false;
  forces_only.compute_pore_sizes = false;  // as drilos-simulate's forces-only rebuilds
  const Remesh full = remesh(PoreNetworkSettings{}), lean = remesh(forces_only);
  const Acc& rebuild = full.rebuild;
  const Acc& transfer = full.transfer;
  const double share_cpu = rebuild.cpu + transfer.cpu + inv.cpu + frc.cpu;
  std::printf("(b) re-meshing every step, %d steps                CPU [s]   wall [s]\n", n_steps);
  std::printf("    rebuilds                               %8.4f  %8.4f  (wall: triangulation %.3f, pores %.3f, throats %.3f)\n",
              rebuild.cpu, rebuild.wall, full.tri, full.pore, full.throat);
  std::printf("    phase transfer                         %8.4f  %8.4f\n", transfer.cpu, transfer.wall);
  std::printf("    forces-only rebuilds (no radii, sizes)  %8.4f  %8.4f  (wall: triangulation %.3f, pores %.3f, throats %.3f)\n",
              lean.rebuild.cpu, lean.rebuild.wall, lean.tri, lean.pore, lean.throat);
  std::printf("    their phase transfer                   %8.4f  %8.4f\n", lean.transfer.cpu, lean.transfer.wall);
  std::printf("    per rebuild + transfer: full %.2f ms CPU, forces-only %.2f ms CPU\n",
              1e3 * (rebuild.cpu + transfer.cpu) / n_steps, 1e3 * (lean.rebuild.cpu + lean.transfer.cpu) / n_steps);
  std::printf("    pore-network share of a coupled run    %8.4f CPU s = %.1f %% of the %.1f s target (115 s / 10)\n",
              share_cpu, 100.0 * share_cpu / target_total_s, target_total_s);

  // (b2) The equilibration's alternative to a forces-only rebuild: the cells kept and their
  // geometry moved (move_pore_network), with every grain moved as above, and with 1 % of
  // the grains moved (a few loose grains, the usual trigger); a refused move (a cell
  // turned over) falls back to a forces-only rebuild, counted
  auto moves = [&](int every) {
    PoreNetworkSettings ns;
    auto cur = build_pore_network(pk.position, pk.radius, pk.box_lo, pk.box_hi);
    drilos::Rng rng(2);
    auto pos = pk.position;
    std::vector<std::uint8_t> moved(pos.size(), 0);
    Acc acc;
    int refused = 0;
    for (int step = 0; step < n_steps; ++step) {
      for (std::size_t i = 0; i < pos.size(); ++i) {
        moved[i] = i % static_cast<std::size_t>(every) == 0;
        if (!moved[i]) continue;
        for (int k = 0; k < 3; ++k)
          pos[i][k] = std::clamp(pos[i][k] + 1e-3 * pk.radius[i] * rng.uniform(-1, 1), pk.box_lo[k], pk.box_hi[k]);
      }
      Timer t1;
      if (!move_pore_network(cur, pos, pk.radius, pk.box_lo, pk.box_hi, moved, ns)) {
        ++refused;
        cur = build_pore_network(pos, pk.radius, pk.box_lo, pk.box_hi, forces_only);
      }
      acc.add(t1);
    }
    std::printf("    kept cells, %3d %% of the grains moved   %8.4f  %8.4f  (%.2f ms CPU per update; %d refused -> rebuilt)\n",
                100 / every, acc.cpu, acc.wall, 1e3 * acc.cpu / n_steps, refused);
  };
  moves(1);
  moves(100);

  // (c) Build time of larger packings
  for (const long n : {10000L, 100000L}) {
    if (n > n_big_max) break;
    const int cells = static_cast<int>(std::lround(std::cbrt(static_cast<double>(n) / 4.0)));
    const auto big = drilos::test::fcc_packing(cells, cells, cells, a, 0.3, 1.0, 3);
    Timer t1;
    const auto bn = build_pore_network(big.position, big.radius, big.box_lo, big.box_hi);
    const double cpu = t1.cpu(), wall = t1.wall();
    std::printf("(c) %6zu spheres: build CPU %.3f s, wall %.3f s (wall: triangulation %.3f, pores %.3f, throats %.3f), "
                "%d pores, %.1f us CPU/sphere\n",
                big.radius.size(), cpu, wall, bn.timings.triangulation, bn.timings.pore_geometry,
                bn.timings.throat_geometry, bn.n_pores(), 1e6 * cpu / static_cast<double>(big.radius.size()));
  }
  return 0;
}
