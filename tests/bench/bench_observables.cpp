// Benchmark of the per-pressure-step observables: wall time per call on networks of 10³–10⁵
// pores and 10³–10⁵ spheres, and the ratio to the budget. Budget: issue 3 asks the coupled
// drainage of a 1000-sphere packing over 150 pc steps in ≤ 11.5 s (10× faster than the
// reference 115 s), i.e. 77 ms per step for everything; the observables get 5 % of it,
// 3.8 ms per step at 1000 spheres (~6000 pores), scaled linearly with size.
//   build/release/tests/bench/bench_observables
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

#include "../unit/coupling/observables_scenes.hpp"
#include "drilos/core/observables.hpp"

using namespace drilos::core;
using namespace drilos::core::scenes;

namespace {

// Best of `reps` runs [ms]
double time_ms(int reps, const std::function<void()>& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  setvbuf(stdout, nullptr, _IONBF, 0);
  const bool large = argc > 1 && std::string(argv[1]) == "--large";
  constexpr double kBudgetPerPoreMs = 3.8 / 6000.0;  // see the header
  std::printf("%-44s %10s %10s %8s\n", "observable", "ms/call", "budget ms", "ratio");
  // Flow observables on jittered lattices, radii over two decades, 30 % air
  for (int n : {18, 46}) {
    if (n > 20 && !large) continue;
    const TestNet net = cubic_lattice(n, 1e-4, 1e-4, 0.3, 2.0, 5);
    const auto g = net.graph();
    const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant((n - 1) * 1e-4);
    std::vector<std::uint8_t> open(net.centre.size());
    drilos::Rng rng(9);
    for (auto& o : open) o = rng.uniform() > 0.3;
    const double budget = kBudgetPerPoreMs * static_cast<double>(open.size());
    PermeabilityWorkspaceHandle pws;
    TortuosityWorkspace tws;
    AxisFlow f{};
    for (FlowSolver solver : {FlowSolver::kCholesky, FlowSolver::kConjugateGradient}) {
      // LDLT on 10⁵ pores takes ~20 s per axis: measured once, on the x axis only
      if (solver == FlowSolver::kCholesky && n > 20) {
        const double t = time_ms(1, [&] {
          f = directional_permeability(g, open, 0, lo, hi, {.solver = solver}, pws);
        });
        std::printf("%-44s %10.2f %10.2f %8.2f   (x axis only, k_x %.3e m²)\n",
                    "permeability x LDLT, 97336 pores", t, budget, t / budget, f.permeability);
        continue;
      }
      const double t = time_ms(3, [&] {
        for (int axis = 0; axis < 3; ++axis)
          f = directional_permeability(g, open, axis, lo, hi, {.solver = solver}, pws);
      });
      char name[96];
      std::snprintf(name, sizeof name, "permeability x,y,z %s, %zu pores",
                    solver == FlowSolver::kCholesky ? "LDLT" : "CG  ", open.size());
      std::printf("%-44s %10.2f %10.2f %8.2f   (k_z %.3e m², |Qin-Qout|/Q %.1e)\n", name, t, budget,
                  t / budget, f.permeability, std::abs(f.inflow - f.outflow) / f.inflow);
    }
    TortuosityResult tr{};
    const double t = time_ms(3, [&] { tr = geometric_tortuosity(g, open, 2, lo, hi, tws); });
    char name[96];
    std::snprintf(name, sizeof name, "tortuosity, %zu pores", open.size());
    std::printf("%-44s %10.2f %10.2f %8.2f   (tau %.4f)\n", name, t, budget, t / budget, tr.tortuosity);
    const double td = time_ms(3, [&] { (void)throat_distribution(net.radius); });
    std::snprintf(name, sizeof name, "throat distribution, %zu throats", net.radius.size());
    std::printf("%-44s %10.2f %10.2f %8.2f\n", name, td, budget, td / budget);
  }
  // Sphere observables: 1e3 and 1e5 spheres of 26 µm in a 5 mm box (section 3 µm pixels)
  for (int n : {1000, 100000}) {
    if (n > 1000 && !large) continue;
    const Vec3 lo = Vec3::Zero(), hi = Vec3::Constant(5e-3);
    const SphereSet s = random_spheres(n, n == 1000 ? 150e-6 : 26e-6, lo, hi, 0.5e-3);
    const double budget = kBudgetPerPoreMs * 6.0 * n;  // ~6 pores per sphere
    LaserLine line;
    char name[96];
    const double tl = time_ms(5, [&] { laser_line(s.position, s.radius, lo, hi, {}, line); });
    std::snprintf(name, sizeof name, "laser line 640 pts, %d spheres", n);
    std::printf("%-44s %10.3f %10.2f %8.3f\n", name, tl, budget, tl / budget);
    PorosityResult pr{};
    const double tp = time_ms(5, [&] { pr = porosity_in_box(s.position, s.radius, lo, hi); });
    std::snprintf(name, sizeof name, "porosity (clipped), %d spheres", n);
    std::printf("%-44s %10.3f %10.2f %8.3f   (phi %.4f)\n", name, tp, budget, tp / budget, pr.porosity);
    SectionWorkspace sws;
    SectionResult sr{};
    const double ts = time_ms(3, [&] {
      sr = section_pore_area(s.position, s.radius, s.aggregate, s.material, lo, hi, {}, sws);
    });
    std::snprintf(name, sizeof name, "section %dx%d px, %d spheres", sr.nx, sr.ny, n);
    std::printf("%-44s %10.2f %10.2f %8.2f   (inter %.3e m²)\n", name, ts, budget, ts / budget, sr.inter_area);
    std::vector<Vec3> v(static_cast<std::size_t>(n), Vec3(1e-3, 0, 0));
    SpeedStats sp;
    const double tv = time_ms(5, [&] { sp.add(v); });
    std::snprintf(name, sizeof name, "speed stats, %d particles", n);
    std::printf("%-44s %10.3f %10.2f %8.3f\n", name, tv, budget, tv / budget);
  }
  return 0;
}
