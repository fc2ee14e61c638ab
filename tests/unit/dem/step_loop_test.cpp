// The step scheduler (step_loop.cpp): the threads own contiguous block ranges and wait only
// for the threads whose pairs reach them; the result must be the one-thread result bit for
// bit, whatever the number of threads, the particle order and the measured thread speeds.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstring>

#include "../../support/dem_scenes.hpp"
#include "dem/contact_kernel.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;
using detail::BlockRange;

namespace {

using test::Crush;
using test::crush_start;
// 3000 spheres: 12 blocks
Crush crush_scene(int threads, bool shuffle) {
  return test::crush_scene({.n_particles = 3000, .seed = 5, .threads = threads, .shuffle = shuffle});
}

struct CrushRun {
  std::uint64_t hash = 0;
  std::vector<CrackRecord> cracks;
  std::int64_t rebuilds = 0;
  double wall_force_N = 0.0;
};

CrushRun crush(int threads, bool shuffle, std::vector<double> speeds = {}) {
  const Crush c = crush_scene(threads, shuffle);
  State s = crush_start(c);
  s.thread_speed = std::move(speeds);
  steps(c.model, s, 250);
  return {state_hash(s), s.cracks, s.n_neighbour_rebuilds, s.walls[5].force_N};
}

bool same_record(const CrackRecord& a, const CrackRecord& b) {
  return a.time_s == b.time_s && a.step == b.step && a.stage == b.stage && a.point == b.point &&
         a.normal == b.normal && a.mode == b.mode && a.bond == b.bond && a.i == b.i && a.j == b.j;
}

void expect_same_run(const CrushRun& a, const CrushRun& ref, const std::string& what) {
  EXPECT_EQ(a.hash, ref.hash) << what;
  EXPECT_EQ(a.wall_force_N, ref.wall_force_N) << what;
  ASSERT_EQ(a.cracks.size(), ref.cracks.size()) << what;
  for (std::size_t q = 0; q < a.cracks.size(); ++q)
    EXPECT_TRUE(same_record(a.cracks[q], ref.cracks[q])) << what << ": crack " << q << " (records in block order)";
}

std::vector<BlockRange> ranges_of(int threads, bool shuffle, std::vector<double> speeds = {}) {
  const Crush c = crush_scene(threads, shuffle);
  State s = crush_start(c);
  s.thread_speed = std::move(speeds);
  update_neighbours(c.model, s);
  return detail::block_ranges(c.model, s);
}

}  // namespace

TEST(StepLoop, TwoAndThreeThreadsGiveTheOneThreadBitsWithBreaksWallsAndRebuilds) {
  const CrushRun ref = crush(1, false);
  // the scene exercises what it claims
  EXPECT_GT(ref.cracks.size(), 10u);
  EXPECT_GT(ref.rebuilds, 2);
  EXPECT_GT(ref.wall_force_N, 0.0);
  bool tensile = false, shear = false;
  for (const auto& cr : ref.cracks) (cr.mode == CrackMode::kTensile ? tensile : shear) = true;
  EXPECT_TRUE(tensile && shear);
  for (int threads : {2, 3}) expect_same_run(crush(threads, false), ref, std::to_string(threads) + " threads");
}

TEST(StepLoop, InLatticeOrderMostBlocksAreEvaluatedAndAdvancedInOnePass) {
  for (int threads : {2, 3, 4}) {
    const std::vector<BlockRange> p = ranges_of(threads, false);
    ASSERT_EQ(p.size(), static_cast<std::size_t>(threads));
    std::size_t fused = 0, covered = 0;
    for (std::size_t r = 0; r < p.size(); ++r) {
      EXPECT_EQ(p[r].s, covered) << "contiguous ranges";
      EXPECT_LE(p[r].s, p[r].mid);
      EXPECT_LE(p[r].mid, p[r].L);
      EXPECT_LE(p[r].L, p[r].e);
      EXPECT_EQ(p[r].wait_from, r == 0 ? 0 : static_cast<int>(r) - 1) << "only the previous thread reaches it";
      fused += p[r].L - p[r].mid;
      covered = p[r].e;
    }
    EXPECT_EQ(covered, 12u);
    // two threads of 6 blocks each, pairs reaching ~1 block ahead
    if (threads == 2) {
      EXPECT_GE(2 * fused, covered) << "the fused pass is at least half of the blocks";
    }
  }
}

TEST(StepLoop, ParticlesInRandomOrderMakeEveryBlockABoundaryAndStillGiveTheOneThreadBits) {
  const std::vector<BlockRange> p = ranges_of(3, true);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p[0].L, p[0].s) << "all of thread 0's blocks have pairs in later threads";
  EXPECT_EQ(p[2].wait_from, 0) << "thread 2 waits for both earlier threads";
  const CrushRun ref = crush(1, true);
  EXPECT_GT(ref.cracks.size(), 10u);
  for (int threads : {2, 3}) expect_same_run(crush(threads, true), ref, std::to_string(threads) + " threads, shuffled");
}

TEST(StepLoop, UnequalThreadSpeedsMoveTheCutsNotTheResult) {
  const std::vector<BlockRange> even = ranges_of(2, false);
  const std::vector<BlockRange> fast0 = ranges_of(2, false, {3.0, 1.0});
  ASSERT_EQ(fast0.size(), 2u);
  EXPECT_GT(fast0[0].e, even[0].e) << "the faster thread takes more blocks";
  EXPECT_GE(fast0[0].e - fast0[0].s, 2 * (fast0[1].e - fast0[1].s));
  expect_same_run(crush(2, false, {3.0, 1.0}), crush(1, false), "2 threads, speeds 3 : 1");
}

TEST(StepLoop, TwoThreadStepsLeaveTheContactArraysTheSizeOfTheList) {
  // The crossing pairs' mailbox lives past the end of the contact force and torque arrays
  // during the steps; afterwards every contact array has the list's size again.
  ASSERT_EQ(ranges_of(2, false).size(), 2u) << "the steps run on two block ranges";
  const Crush c = crush_scene(2, false);
  State s = crush_start(c);
  steps(c.model, s, 60);
  const Contacts& k = s.contacts;
  ASSERT_GT(k.size(), 0u);
  EXPECT_EQ(k.force.size(), k.size());
  EXPECT_EQ(k.torque_j.size(), k.size());
  EXPECT_EQ(k.torque_i.size(), k.size());
  EXPECT_EQ(k.normal_force.size(), k.size());
}

TEST(StepLoop, AThreadTeamSmallerThanAskedForRunsAloneAndGivesTheOneThreadBits) {
  // steps() asked for two threads from inside a parallel region (no nesting): each outer
  // thread gets a team of one, which runs the whole range without the crossing pairs'
  // mailbox; each of the two independent runs must give the one-thread bits.
  const CrushRun ref = crush(1, false);
  const int saved_levels = omp_get_max_active_levels();
  omp_set_max_active_levels(1);
  std::atomic<int> outer{0};
  CrushRun runs[2];
#pragma omp parallel num_threads(2)
  {
    if (omp_get_num_threads() == 2) {
      ++outer;
      runs[omp_get_thread_num()] = crush(2, false);
    }
  }
  omp_set_max_active_levels(saved_levels);
  ASSERT_EQ(outer.load(), 2) << "the outer region had two threads";
  for (int t = 0; t < 2; ++t) expect_same_run(runs[t], ref, "outer thread " + std::to_string(t));
}
