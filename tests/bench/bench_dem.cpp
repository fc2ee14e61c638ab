// DEM throughput benchmark (issue 2): a bonded random packing of 10 000 spheres (about
// 9 bonded contacts each, FCC-jittered, polydisperse), 1000 steps, on 1 thread and on all
// threads. Prints contact updates per second per core and particle-steps per second, and
// their ratio to the target (50 M contact updates / s / core) and to a typical established
// DEM code (~5 M).
//
//   build/release/tests/bench/bench_dem [n_particles] [n_steps] [--shuffle] [--repeat N (3)]
//                                       [--packing FILE.h5 (instead of the lattice)] [--sort]
//
// --sort relabels the particles in spatial order first (sort_spatially, packing.hpp).
//
// With more than one CPU it also runs 1 thread pinned to each CPU and gives the all-thread
// rate against the sum of those (parallel efficiency; the speed-up on equal cores).
#include <omp.h>

#include <sched.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "../support/dem_scenes.hpp"
#include "drilos/base/random.hpp"
#include "drilos/core/dem.hpp"
#include "drilos/core/packing.hpp"

using namespace drilos;
using namespace drilos::core;

namespace {

struct Result {
  double seconds = 0, cpu_seconds = 0, contacts_per_step = 0, pairs = 0;
  std::int64_t rebuilds = 0, steps = 0;
  std::uint64_t hash = 0;
};

// CPU time of the process, all threads [s]: on a loaded machine, work per CPU-second is a
// fairer per-core figure than work per wall-second.
double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::size_t touching(const State& s) {
  std::size_t n = 0;
  for (auto f : s.contacts.flags) n += (f & kTouching) ? 1 : 0;
  return n;
}

Result run(const Packing& packing, int threads, std::int64_t n_steps) {
  DemSettings settings;
  settings.n_threads = threads;
  MaterialParams mat;
  mat.young_Pa = 6.7e6;
  mat.bond_strength_Pa = 1e9;  // strong bonds: the packing deforms without breaking
  Model model = make_model(packing, {mat}, settings);
  State state = make_state(model, packing);
  test::walls_off(state);
  // Drift the whole packing by ~2 skins over the run (neighbour rebuilds happen) plus a
  // random thermal part of the same order
  Rng rng(7);
  const double drift = 2.0 * model.verlet_skin / (static_cast<double>(n_steps) * state.dt_s);
  for (auto& v : state.velocity)
    v = Vec3(drift, 0.5 * drift, 0.0) + drift * Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  steps(model, state, 20);  // warm-up (first touches, caches)
  const std::int64_t rebuilds0 = state.n_neighbour_rebuilds;
  const std::size_t c0 = touching(state);
  const double c0_cpu = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  steps(model, state, n_steps);
  const auto t1 = std::chrono::steady_clock::now();
  const double c1_cpu = process_cpu_seconds();
  Result r;
  r.seconds = std::chrono::duration<double>(t1 - t0).count();
  r.cpu_seconds = c1_cpu - c0_cpu;
  r.contacts_per_step = 0.5 * static_cast<double>(c0 + touching(state));
  r.pairs = static_cast<double>(state.contacts.size());
  r.rebuilds = state.n_neighbour_rebuilds - rebuilds0;
  r.steps = n_steps;
  r.hash = state_hash(state);
  return r;
}

void report(const char* label, int threads, const Result& r, std::size_t n) {
  const double cups = r.contacts_per_step * static_cast<double>(r.steps) / r.seconds;
  const double per_core = cups / threads;
  const double psteps = static_cast<double>(n) * static_cast<double>(r.steps) / r.seconds;
  std::printf("%-12s threads %2d: %.3f s, %.0f contacts/step (%.0f pairs listed), %lld rebuilds\n", label, threads,
              r.seconds, r.contacts_per_step, r.pairs, static_cast<long long>(r.rebuilds));
  std::printf("             contact updates/s: %.3e total, %.3e per core (%.2f x target 5.0e7, %.1f x 5e6 reference)\n",
              cups, per_core, per_core / 5e7, per_core / 5e6);
  std::printf("             particle-steps/s:  %.3e total, %.3e per core; state hash %016llx\n", psteps,
              psteps / threads, static_cast<unsigned long long>(r.hash));
  const double cups_cpu = r.contacts_per_step * static_cast<double>(r.steps) / r.cpu_seconds;
  std::printf("             per CPU-second (%.3f s CPU, %.0f %% of %d cores busy): %.3e contact updates/s "
              "(%.2f x target), %.3e particle-steps/s\n",
              r.cpu_seconds, 100.0 * r.cpu_seconds / (r.seconds * threads), threads, cups_cpu, cups_cpu / 5e7,
              static_cast<double>(n) * static_cast<double>(r.steps) / r.cpu_seconds);
}

// Median and best of a set of rates
struct Spread {
  double median = 0, best = 0;
};
Spread spread(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size();
  return {m % 2 ? v[m / 2] : 0.5 * (v[m / 2 - 1] + v[m / 2]), v.back()};
}

}  // namespace

int main(int argc, char** argv) {
  test::BondedPackingSpec spec;
  std::int64_t n_steps = 1000;
  int repeats = 3;
  int pos = 0;
  std::string packing_file;
  bool sort = false;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--shuffle") == 0) {
      spec.shuffle = true;
    } else if (std::strcmp(argv[a], "--packing") == 0 && a + 1 < argc) {
      packing_file = argv[++a];
    } else if (std::strcmp(argv[a], "--sort") == 0) {
      sort = true;
    } else if (std::strcmp(argv[a], "--repeat") == 0 && a + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++a]));
    } else if (pos == 0) {
      spec.n_particles = static_cast<std::size_t>(std::atol(argv[a]));
      ++pos;
    } else {
      n_steps = std::atol(argv[a]);
    }
  }
  const auto tb0 = std::chrono::steady_clock::now();
  Packing packing = packing_file.empty() ? test::bonded_lattice_packing(spec) : read_packing_h5(packing_file);
  if (sort) sort_spatially(packing);
  const std::string order_label = (packing_file.empty() ? std::string(spec.shuffle ? "shuffled lattice" : "lattice")
                                                         : packing_file) + (sort ? ", sorted spatially," : "");
  const double t_build = std::chrono::duration<double>(std::chrono::steady_clock::now() - tb0).count();
  std::vector<int> per(packing.size(), 0);
  for (const auto& b : packing.bonds) ++per[static_cast<std::size_t>(b.i)], ++per[static_cast<std::size_t>(b.j)];
  int lo = 1 << 30, hi = 0;
  for (int k : per) lo = std::min(lo, k), hi = std::max(hi, k);
  std::printf("bench_dem: %zu spheres, %zu bonds (%.2f per sphere, min %d, max %d), %s order, %lld steps, "
              "%d repeats; scene built in %.2f s\n",
              packing.size(), packing.bonds.size(), 2.0 * static_cast<double>(packing.bonds.size()) / static_cast<double>(packing.size()),
              lo, hi, order_label.c_str(), static_cast<long long>(n_steps), repeats, t_build);
  // 1 thread and all threads, interleaved (a machine whose speed drifts affects both alike).
  // With more than one CPU also 1 thread pinned to each CPU in turn: the cores of a virtual
  // machine can run at different speeds for minutes (seen here: 1.5x), so the fair yardstick
  // of the all-thread rate is the sum of the cores' one-thread rates measured in the same
  // minute (parallel efficiency), and its ratio to their mean the speed-up on equal cores.
  const int all = omp_get_max_threads();
  cpu_set_t mask;
  CPU_ZERO(&mask);
  const bool have_mask = sched_getaffinity(0, sizeof mask, &mask) == 0;
  std::vector<int> cpus;
  for (int c = 0; have_mask && c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &mask)) cpus.push_back(c);
  const bool per_core = all > 1 && cpus.size() > 1;
  std::vector<double> rate1, rate_all, speedup, efficiency, equal_speedup;
  bool same_hash = true;
  for (int rep = 0; rep < repeats; ++rep) {
    const Result r1 = run(packing, 1, n_steps);
    report("1 thread", 1, r1, packing.size());
    rate1.push_back(r1.contacts_per_step * static_cast<double>(r1.steps) / r1.seconds);
    double core_sum = 0.0;
    if (per_core) {
      for (int c : cpus) {
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(c, &one);
        sched_setaffinity(0, sizeof one, &one);
        const Result rc = run(packing, 1, n_steps);
        const double rate = rc.contacts_per_step * static_cast<double>(rc.steps) / rc.seconds;
        core_sum += rate;
        std::printf("1 thread on CPU %d: %.3e contact updates/s\n", c, rate);
        same_hash = same_hash && rc.hash == r1.hash;
      }
      sched_setaffinity(0, sizeof mask, &mask);
    }
    if (all > 1) {
      const Result ra = run(packing, all, n_steps);
      report("all threads", all, ra, packing.size());
      const double rate = ra.contacts_per_step * static_cast<double>(ra.steps) / ra.seconds;
      rate_all.push_back(rate);
      speedup.push_back(r1.seconds / ra.seconds);
      same_hash = same_hash && r1.hash == ra.hash;
      if (per_core) {
        efficiency.push_back(rate / core_sum);
        equal_speedup.push_back(rate / (core_sum / static_cast<double>(cpus.size())));
        std::printf("all threads against the cores' one-thread rates (sum %.3e): efficiency %.2f, speed-up on "
                    "equal cores %.2f\n",
                    core_sum, efficiency.back(), equal_speedup.back());
      }
    }
  }
  const Spread s1 = spread(rate1);
  std::printf("summary (%d runs): 1 thread %.3e contact updates/s per core median, %.3e best (%.2f / %.2f x target 5.0e7)\n",
              repeats, s1.median, s1.best, s1.median / 5e7, s1.best / 5e7);
  if (all > 1) {
    const Spread sa = spread(rate_all), su = spread(speedup);
    std::printf("summary (%d runs): %d threads %.3e total median (%.3e per core), %.3e best; speed-up %.2f median; "
                "hash %s across thread counts\n",
                repeats, all, sa.median, sa.median / all, sa.best, su.median, same_hash ? "identical" : "DIFFERENT");
    if (per_core) {
      const Spread se = spread(efficiency), sq = spread(equal_speedup);
      std::printf("summary (%d runs): %d threads against the sum of the %zu cores' one-thread rates: efficiency %.2f "
                  "median, speed-up on equal cores %.2f median (%.2f best)\n",
                  repeats, all, cpus.size(), se.median, sq.median, sq.best);
    }
  }
  return 0;
}
