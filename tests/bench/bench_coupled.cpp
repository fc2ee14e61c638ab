// Benchmark of the drainage loop on a ~1000-sphere bonded packing (issue 3):
//  (a) rigid invasion over 150 pc steps,
//  (b) coupled drainage over 150 pc steps with exactly 1000 DEM steps each (re-triangulating
//      after every step, which the reference implementation does not do).
// Prints wall times and their split; target for (b): ≥ 10× faster than 115 s.
//   build/release/tests/bench/bench_coupled [n_pc_steps=150] [dem_steps=1000] [dem_threads=0 (auto)]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "../unit/coupling/test_scene.hpp"
#include "drilos/core/drainage_run.hpp"
#include "drilos/core/pore_network.hpp"

namespace {

using namespace drilos::core;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct Split {
  double network = 0, invasion = 0, forces = 0, dem = 0, observe = 0;
  void add(const StepRecord& r) {
    network += r.t_triangulation;
    invasion += r.t_invasion;
    forces += r.t_forces;
    dem += r.t_dem;
    observe += r.t_observe;
  }
};

// Entry-pressure share of a network build: recompute the MS-P radius of every throat.
double entry_pressure_time(const PoreNetwork& net, const Packing& p) {
  const auto t0 = Clock::now();
  double sink = 0.0;
  for (std::int32_t t = 0; t < net.n_throats(); ++t) {
    const auto& v = net.throat_vertex[static_cast<std::size_t>(t)];
    if (v[0] < 0 || v[1] < 0 || v[2] < 0) continue;
    std::array<Vec3, 3> c;
    std::array<double, 3> r;
    for (int k = 0; k < 3; ++k) {
      c[static_cast<std::size_t>(k)] = p.position[static_cast<std::size_t>(v[k])];
      r[static_cast<std::size_t>(k)] = p.radius[static_cast<std::size_t>(v[k])];
    }
    sink += pore_geometry::msp_entry_radius(c, r);
  }
  const double t = since(t0);
  if (sink < 0) std::printf("%g\n", sink);
  return t;
}

void print_split(const char* name, double total, const Split& s, double entry_per_build,
                 std::int64_t n_builds) {
  const double entry = entry_per_build * static_cast<double>(n_builds);
  std::printf("%s: total %.3f s\n", name, total);
  std::printf("  triangulation + geometry  %8.3f s  (%lld network builds)\n", s.network - entry,
              static_cast<long long>(n_builds));
  std::printf("  entry pressures (MS-P)    %8.3f s  (estimated: %.4f s per build)\n", entry, entry_per_build);
  std::printf("  invasion + phase transfer %8.3f s\n", s.invasion);
  std::printf("  fluid forces + bridges    %8.3f s\n", s.forces);
  std::printf("  DEM                       %8.3f s\n", s.dem);
  std::printf("  observables               %8.3f s\n", s.observe);
}

}  // namespace

int main(int argc, char** argv) {
  const int n_pc = argc > 1 ? std::atoi(argv[1]) : 150;
  const long dem_steps = argc > 2 ? std::atol(argv[2]) : 1000;
  const int dem_threads = argc > 3 ? std::atoi(argv[3]) : 0;  // DEM threads, 0 = auto (1 below 2048 spheres)
  drilos::test::SceneSettings sc;
  sc.cells_x = 6;
  sc.cells_y = 6;
  sc.cells_z = 8;
  sc.vacancy_fraction = 0.13;
  sc.blocks_per_axis = 3;
  sc.seed = 11;
  sc.radius_classes = 3;  // a few primary sizes, as in drilos-pack packings
  const Packing packing = drilos::test::fcc_packing(sc);
  std::printf("packing: %zu spheres, %zu bonds, box %.3g x %.3g x %.3g mm\n", packing.size(),
              packing.bonds.size(), 1e3 * packing.box_hi.x(), 1e3 * packing.box_hi.y(),
              1e3 * packing.box_hi.z());
  const double pc_step = 10000.0 / n_pc;
  const auto pcs = DrainageSettings::default_pc_steps(pc_step, pc_step * n_pc, pc_step);

  // Entry-pressure cost of one network build
  const PoreNetwork net0 = build_pore_network(packing.position, packing.radius, packing.box_lo, packing.box_hi);
  const double entry_per_build = entry_pressure_time(net0, packing);
  std::printf("network: %d pores, %d throats\n", net0.n_pores(), net0.n_throats());

  // (a) Rigid invasion
  {
    SimulationSettings s;
    s.rigid = true;
    s.drainage.pc_steps = pcs;
    const auto t0 = Clock::now();
    const RunResult r = run_drainage(packing, s);
    const double total = since(t0);
    Split sp;
    for (const auto& x : r.steps) sp.add(x);
    print_split("(a) rigid invasion", total, sp, entry_per_build, 1);
    std::printf("  final Sw %.4f at %.0f Pa\n", r.steps.back().saturation, r.steps.back().pc);
  }
  // (b) Coupled drainage, fixed DEM work per step
  {
    SimulationSettings s;
    s.drainage.pc_steps = pcs;
    s.equilibrium_tolerance = 0.0;  // never "converged": exactly dem_steps per pc step
    s.equilibrium_min_steps = dem_steps;
    s.equilibrium_max_steps = dem_steps;
    s.equilibrium_check_interval = dem_steps;
    s.materials[kMatrix].bond_strength_Pa = 1e6;  // strong bonds: the bench measures cost, not crushing
    s.dem.n_threads = dem_threads;
    const auto t0 = Clock::now();
    const RunResult r = run_drainage(packing, s);
    const double total = since(t0);
    Split sp;
    for (const auto& x : r.steps) sp.add(x);
    print_split("(b) coupled drainage", total, sp, entry_per_build, static_cast<std::int64_t>(r.steps.size()) + 1);
    const double dem_rate = static_cast<double>(packing.size()) * static_cast<double>(dem_steps) *
                            static_cast<double>(r.steps.size()) / sp.dem;
    std::printf("  DEM throughput %.3g particle-steps/s\n", dem_rate);
    std::printf("  final Sw %.4f, strain %.3e, cracks %lld\n", r.steps.back().saturation,
                r.steps.back().strain,
                static_cast<long long>(r.steps.back().cracks_cum[0] + r.steps.back().cracks_cum[1] +
                                       r.steps.back().cracks_cum[2] + r.steps.back().cracks_cum[3]));
    std::printf("  target: 115 s / 10 = 11.5 s -> %s (speed-up %.1fx; %.1fx without observables)\n",
                total <= 11.5 ? "met" : "NOT met", 115.0 / total, 115.0 / (total - sp.observe));
  }
  return 0;
}
