// The step scheduler: the order in which the passes of contact_kernel.hpp run over the
// blocks, and on how many threads. steps() runs one OpenMP parallel region per Verlet list;
// contact_forces() evaluates the forces alone. Fixed block order and per-block partial sums:
// results do not depend on the number of threads. The results of the pairs that cross from
// one thread's particles to a later thread's reach that thread through a mailbox (below).
#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "dem/contact_kernel.hpp"

namespace drilos::core {
namespace detail {
namespace {

// ---- Synchronisation: spin briefly (the waits are microseconds), then sleep on a futex ----

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// A counter that threads wait on until it reaches a value; set() publishes (release) the
// writes made before it. The waiter spins for up to ~1 ms (a step of 10 000 spheres takes
// ~0.4 ms on two threads; a shorter spin that then slept cost 6 % efficiency in bench_dem,
// the wake-up of a virtual CPU being slow) and then sleeps (std::atomic::wait, a futex), so
// a preempted partner costs no more than a wake-up.
class Counter {
  static constexpr int kSpin = 30000;  // pauses (~30–70 cycles each)

 public:
  void set(int v) {
    value_.store(v, std::memory_order_seq_cst);
    if (sleepers_.load(std::memory_order_seq_cst) > 0) value_.notify_all();
  }
  void wait_until(int v) const {
    for (int n = 0; n < kSpin; ++n) {
      if (value_.load(std::memory_order_acquire) >= v) return;
      cpu_relax();
    }
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    for (int seen = value_.load(std::memory_order_seq_cst); seen < v; seen = value_.load(std::memory_order_acquire))
      value_.wait(seen, std::memory_order_acquire);
    sleepers_.fetch_sub(1, std::memory_order_relaxed);
  }

 private:
  alignas(64) std::atomic<int> value_{0};
  mutable std::atomic<int> sleepers_{0};
};

// A barrier of n threads; each thread counts the barriers it passed in `passed`.
class Barrier {
 public:
  explicit Barrier(int n) : n_(n) {}
  void wait(int& passed) {
    ++passed;
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      arrived_.store(0, std::memory_order_relaxed);
      released_.set(passed);
    } else {
      released_.wait_until(passed);
    }
  }

 private:
  alignas(64) std::atomic<int> arrived_{0};
  Counter released_;
  int n_;
};

// ---- The plan: contiguous block ranges, one per thread ----------------------------------
//
// A block's pairs are (i, j > i) with i in the block, so its contacts read its own and later
// blocks' particles, and a particle gets its pairs from its own and earlier blocks. Thread r
// owns blocks [s, e). Per step it
//   A. evaluates the contacts of its boundary blocks [L, e) (those with a pair in a later
//      thread's blocks) and signals that (thread 0 first ends the previous step: walls,
//      clock, and signals that);
//   B. evaluates the contacts of [s, mid) (the blocks that earlier threads' pairs reach);
//   C. waits for the walls, then evaluates and advances [mid, L) block by block (the
//      contact results still in cache);
//   D. waits for the signals of the earlier threads whose pairs reach it (from thread
//      `wait_from` on) and advances [s, mid), then [L, e);
// then one barrier, after which every thread reads the same verdict of the step. A thread
// never advances a particle that another thread's pending contacts read, and every particle
// sums its pairs in the same order as on one thread. With particles in spatial order (a
// lattice, the layers of a packing) the boundary is a few blocks and most of the work is in
// C; in random order every block is boundary and the step is a contact pass and a particle
// pass with one point-to-point wait between them.
using Range = BlockRange;

// The ranges for nt threads whose speeds are `speed` (equal when empty or of another size),
// cut where the cost reaches each thread's share; empty when a thread would get no block.
std::vector<Range> try_plan(const Kernel& K, const std::vector<std::size_t>& reach,
                            const std::vector<double>& cum, int nt, const std::vector<double>& speed) {
  std::vector<Range> plan(static_cast<std::size_t>(nt));
  const double total = cum.back();
  const bool weighted = speed.size() == static_cast<std::size_t>(nt);
  double speed_sum = 0.0;
  for (int r = 0; r < nt && weighted; ++r) speed_sum += speed[static_cast<std::size_t>(r)];
  double share = 0.0;
  std::size_t b = 0;
  for (int r = 0; r < nt; ++r) {
    Range& g = plan[static_cast<std::size_t>(r)];
    g.s = b;
    share += weighted ? speed[static_cast<std::size_t>(r)] / speed_sum : 1.0 / static_cast<double>(nt);
    const double target = total * share;
    while (b < K.nb && (r + 1 == nt || cum[b + 1] <= target)) ++b;
    g.e = b;
    if (g.e == g.s) return {};
  }
  std::vector<std::size_t> far(plan.size(), 0);  // the last block each thread's pairs read
  for (std::size_t r = 0; r < plan.size(); ++r) {
    Range& g = plan[r];
    g.L = g.e;
    for (std::size_t q = g.s; q < g.e; ++q) {
      far[r] = std::max(far[r], reach[q]);
      if (reach[q] >= g.e && g.L == g.e) g.L = q;
    }
    std::size_t touched = g.s;  // the first block that no earlier thread's pairs reach
    g.wait_from = static_cast<int>(r);
    for (std::size_t q = 0; q < r; ++q)
      if (far[q] >= g.s) {
        touched = std::max(touched, far[q] + 1);
        g.wait_from = std::min(g.wait_from, static_cast<int>(q));
      }
    g.reached = touched;
    g.mid = std::min(touched, g.L);
  }
  return plan;
}

// What the plans of one neighbour list are made from: reach[b], the last block whose particles
// block b's pairs read; cum[b], the cost of the blocks before b (a block's contacts plus twice
// its particles: the particle pass reads every pair twice).
struct PlanInputs {
  std::vector<std::size_t> reach;
  std::vector<double> cum;
};

PlanInputs plan_inputs(const Kernel& K) {
  PlanInputs in;
  std::vector<std::size_t>& reach = in.reach;
  std::vector<double>& cum = in.cum;
  reach.resize(K.nb);
  cum.assign(K.nb + 1, 0.0);
  for (std::size_t b = 0; b < K.nb; ++b) {
    std::size_t far = b;
    const std::size_t k0 = static_cast<std::size_t>(K.offset[b * kBlock]);
    const std::size_t k1 = static_cast<std::size_t>(K.offset[block_end(K, b)]);
    for (std::size_t k = k0; k < k1; ++k) far = std::max(far, static_cast<std::size_t>(K.cj[k]) / kBlock);
    reach[b] = far;
    cum[b + 1] = cum[b] + static_cast<double>(k1 - k0) + 2.0 * static_cast<double>(block_end(K, b) - b * kBlock);
  }
  return in;
}

// One thread's plan: every block, no boundary.
std::vector<Range> whole(const Kernel& K) { return {Range{0, 0, K.nb, K.nb, 0, 0}}; }

// The plan for at most nt threads (fewer when there are fewer blocks).
std::vector<Range> plan_ranges(const Kernel& K, const PlanInputs& in, int nt, const std::vector<double>& speed) {
  for (; nt > 1; --nt) {
    std::vector<Range> plan = try_plan(K, in.reach, in.cum, nt, speed);
    if (!plan.empty()) return plan;
  }
  return whole(K);
}

// ---- The mailbox of the crossing pairs ---------------------------------------------------
//
// A pair (i, j) whose i belongs to thread w and j to a later thread r is evaluated by w (its
// phase A) and summed into j by r (its phase D). Read there from the contact arrays, the
// results come from lines that w has just written and that r's reads of the previous step
// had shared, scattered among w's own pairs: on this 2-core VM those transfers made up ~11 %
// of a 10 000-sphere step (docs/benchmarks.md § DEM engine). So each such pair also gets a
// slot past the contact arrays' end (force and torque on j), numbered in the order r reads
// them; w copies the pair's results there after its A, and r's particle pass reads the slot
// through a remapped copy of by_j. The values are copies: the sums, and so the results, are
// those of one thread bit for bit.
// Per writer thread: the (contact, slot) pairs it copies after its phase A.
using Mailbox = std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>>;

// The mailbox of `plan` for a list of nc contacts: `by_j` becomes the list's own by_j0 with
// each crossing entry replaced by its slot; returns the number of slots.
std::size_t build_mailbox(const Kernel& K, const std::vector<Range>& plan, std::size_t nc,
                          std::span<const std::int32_t> by_j0, std::vector<std::int32_t>& by_j, Mailbox& mb) {
  by_j.assign(by_j0.begin(), by_j0.end());
  mb.resize(plan.size());
  for (auto& list : mb) list.clear();  // (their buffers kept)
  std::size_t m = 0;
  for (std::size_t r = 1; r < plan.size(); ++r) {
    // (only the blocks that earlier threads' pairs reach have crossing entries)
    const std::size_t p0 = plan[r].s * kBlock, p1 = std::min(K.n, std::min(plan[r].e, plan[r].reached) * kBlock);
    for (std::size_t p = p0; p < p1; ++p)
      for (std::int32_t q = K.by_j_offset[p]; q < K.by_j_offset[p + 1]; ++q) {
        const std::int32_t k = by_j0[static_cast<std::size_t>(q)];
        const auto i = static_cast<std::size_t>(K.ci[k]);
        if (i >= p0) continue;  // a pair of r's own
        std::size_t w = r - 1;  // the thread that owns i
        while (i < plan[w].s * kBlock) --w;
        const auto slot = static_cast<std::int32_t>(nc + m++);
        mb[w].emplace_back(k, slot);
        by_j[static_cast<std::size_t>(q)] = slot;
      }
  }
  return m;
}

// Points the kernel at the mailbox of `plan` (its by_j in State::scratch_by_j), the contact
// force and torque arrays grown to hold its slots (a growth that moves them moves the
// kernel's pointers too).
void use_mailbox(Kernel& K, State& s, const std::vector<Range>& plan, std::size_t nc, const std::int32_t* by_j0,
                 Mailbox& mb) {
  Contacts& c = s.contacts;
  const std::size_t slots = build_mailbox(K, plan, nc, {by_j0, c.by_j_contact.size()}, s.scratch_by_j, mb);
  if (c.force.size() < nc + slots) {
    c.force.resize(nc + slots);
    c.torque_j.resize(nc + slots);
    K.f_out = c.force.data();
    K.tj_out = c.torque_j.data();
  }
  K.by_j = s.scratch_by_j.data();
}

// Thread w's copies into the mailbox, after its phase A. On x86-64 with non-temporal stores:
// the slots' lines are not fetched from the reader's cache first (10 000 spheres, 2 threads:
// the median speed-up 1.80 → 1.84 over 8 alternating rounds, docs/benchmarks.md); the fence
// orders them before the signal that releases the reader.
void post(const Kernel& K, const Mailbox& mb, std::size_t w) {
#if defined(__x86_64__)
  for (const auto& [k, slot] : mb[w]) {
    auto* f_slot = reinterpret_cast<long long*>(K.f_out[slot].data());
    auto* t_slot = reinterpret_cast<long long*>(K.tj_out[slot].data());
    for (int a = 0; a < 3; ++a) {
      _mm_stream_si64(f_slot + a, std::bit_cast<long long>(K.f_out[k][a]));
      _mm_stream_si64(t_slot + a, std::bit_cast<long long>(K.tj_out[k][a]));
    }
  }
  _mm_sfence();
#else
  for (const auto& [k, slot] : mb[w]) {
    K.f_out[slot] = K.f_out[k];
    K.tj_out[slot] = K.tj_out[k];
  }
#endif
}

// Steps between two re-balancings of the ranges by the threads' measured speeds
constexpr std::int64_t kBalanceInterval = 32;

// New speeds from each thread's work per step (cost units of its range) over its busy time
// [s], blended with the old ones (a core that slows down for a while gets less work, and
// more again later). The cores of a virtual machine can differ by 1.5× for minutes.
void update_speeds(std::vector<double>& speed, const std::vector<Range>& plan, const PlanInputs& in,
                   const std::vector<double>& busy_s) {
  const std::size_t nt = plan.size();
  if (speed.size() != nt) speed.assign(nt, 1.0);
  double sum = 0.0;
  std::vector<double> measured(nt, 0.0);
  for (std::size_t r = 0; r < nt; ++r) {
    const double work = in.cum[plan[r].e] - in.cum[plan[r].s];
    if (!(busy_s[r] > 0.0) || !(work > 0.0)) return;
    measured[r] = work / busy_s[r];
    sum += measured[r];
  }
  for (std::size_t r = 0; r < nt; ++r) speed[r] = 0.5 * speed[r] + 0.5 * measured[r] / sum * static_cast<double>(nt);
}

// One thread's verdict of a step over its blocks, and its crack records (with their blocks).
struct alignas(64) Partial {
  LargestTwo moved;
  bool bad = false, breaks = false;
  std::vector<CrackRecord> cracks;
  std::vector<std::size_t> crack_block;
  void reset() {
    moved = LargestTwo{};
    bad = breaks = false;
    cracks.clear();
    crack_block.clear();
  }
};

void contacts_of(const Model& model, const Kernel& K, std::size_t b, Partial& P) {
  contact_block(K, b, K.blk + b * kStride);
  record_cracks_block(model, K, b, P.cracks);
  P.crack_block.resize(P.cracks.size(), b);
}

// The crack records of a step in block order (each block's in contact order), stamped.
void merge_cracks(State& s, const std::vector<Partial>& parts) {
  std::vector<std::pair<std::size_t, const CrackRecord*>> all;
  for (const Partial& P : parts)
    for (std::size_t q = 0; q < P.cracks.size(); ++q) all.emplace_back(P.crack_block[q], &P.cracks[q]);
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [b, cr] : all) append_cracks(s, cr, cr + 1);
}

// End of a step after the particle pass: wall totals, wall motion, clock.
void finish_step(const Model& model, State& s, const Kernel& K) {
  sum_walls(s, K);
  apply_walls(model, s);
  s.time_s += s.dt_s;
  ++s.step;
}

}  // namespace

void run_steps(const Model& model, State& s, std::int64_t n) {
  using Clock = std::chrono::steady_clock;
  const int nt_max = thread_count(model);
  bool rebuild = false;
  std::int64_t done = 0;
  while (done < n) {
    update_neighbours(model, s, rebuild);
    Kernel K = make_kernel(model, s);
    // (one thread: the whole range, without the pass over the contacts that a cut needs)
    const PlanInputs inputs = nt_max > 1 ? plan_inputs(K) : PlanInputs{};
    std::vector<Range> plan = nt_max > 1 ? plan_ranges(K, inputs, nt_max, s.thread_speed) : whole(K);
    const int nt = static_cast<int>(plan.size());
    // The crossing pairs' mailbox (slots past the nc contacts), rebuilt with every new plan
    const std::size_t nc = s.contacts.size();
    const std::int32_t* const by_j0 = K.by_j;
    Mailbox mailbox;
    if (nt > 1) use_mailbox(K, s, plan, nc, by_j0, mailbox);
    const std::int64_t todo = n - done;
    std::int64_t taken = 0;
    bool moved = false, failed = false;
    Barrier barrier(nt);
    // signal[r] = t + 1: thread r's boundary contacts of step t are done
    std::vector<Counter> signal(static_cast<std::size_t>(nt));
    Counter walls_done;  // = t + 1: thread 0 has ended step t − 1 (walls moved, clock)
    std::vector<Partial> partial[2] = {std::vector<Partial>(static_cast<std::size_t>(nt)),
                                       std::vector<Partial>(static_cast<std::size_t>(nt))};
    std::vector<double> busy_s(static_cast<std::size_t>(nt), 0.0);  // since the last balancing
    // One parallel region until the next rebuild; thread 0 also ends step t − 1 (walls,
    // clock, cracks) at the start of step t, which the contacts read neither of.
#pragma omp parallel num_threads(nt)
    {
      const int r = omp_get_thread_num();
      // A team smaller than asked for (nested or limited OpenMP): thread 0 runs it all
      const bool full = omp_get_num_threads() == nt;
      if (!full && r == 0) {
        plan = whole(K);
        K.by_j = by_j0;
      }
      if (full || r == 0) {
        const int team = full ? nt : 1;
        Barrier solo(1);
        Barrier& bar = full ? barrier : solo;
        int passed = 0;
        Range g = plan[static_cast<std::size_t>(r)];
        for (std::size_t b = g.s; b < g.e; ++b) pack_block(K, b);
        bar.wait(passed);
        for (std::int64_t t = 0; t < todo; ++t) {
          const int step_mark = static_cast<int>(t + 1);
          const bool timed = team > 1;  // the busy time of each thread sizes the cuts
          const Clock::time_point t0 = timed ? Clock::now() : Clock::time_point{};
          Clock::duration waited{};
          if (r == 0) {
            if (t > 0) finish_step(model, s, K);
            if (team > 1) walls_done.set(step_mark);
          }
          std::vector<Partial>& parts = partial[t & 1];
          Partial& P = parts[static_cast<std::size_t>(r)];
          P.reset();
          for (std::size_t b = g.L; b < g.e; ++b) contacts_of(model, K, b, P);  // A
          if (r + 1 < team) {
            post(K, mailbox, static_cast<std::size_t>(r));
            signal[static_cast<std::size_t>(r)].set(step_mark);
          }
          for (std::size_t b = g.s; b < g.mid; ++b) contacts_of(model, K, b, P);  // B
          if (r > 0) {
            const Clock::time_point w0 = Clock::now();
            walls_done.wait_until(step_mark);
            waited += Clock::now() - w0;
          }
          for (std::size_t b = g.mid; b < g.L; ++b) {  // C
            contacts_of(model, K, b, P);
            advance_block(K, b, K.blk + b * kStride);
          }
          if (g.wait_from < r) {  // D
            const Clock::time_point w0 = Clock::now();
            for (int q = g.wait_from; q < r; ++q) signal[static_cast<std::size_t>(q)].wait_until(step_mark);
            waited += Clock::now() - w0;
          }
          for (std::size_t b = g.s; b < g.mid; ++b) advance_block(K, b, K.blk + b * kStride);
          for (std::size_t b = g.L; b < g.e; ++b) advance_block(K, b, K.blk + b * kStride);
          for (std::size_t b = g.s; b < g.e; ++b) {
            const double* part = K.blk + b * kStride;
            P.moved.add(part[kSlotMoved]);
            P.moved.add(part[kSlotMoved2]);
            P.bad = P.bad || part[kSlotBadForce] >= 0.0 || part[kSlotBadMotion] >= 0.0;
            P.breaks = P.breaks || part[kSlotBreaks] > 0.0;
          }
          if (timed)
            busy_s[static_cast<std::size_t>(r)] += std::chrono::duration<double>(Clock::now() - t0 - waited).count();
          bar.wait(passed);
          // The step's verdict, the same on every thread
          LargestTwo top;
          bool bad = false, breaks = false;
          for (int q = 0; q < team; ++q) {
            const Partial& Q = parts[static_cast<std::size_t>(q)];
            top.add(Q.moved.d1);
            top.add(Q.moved.d2);
            bad = bad || Q.bad;
            breaks = breaks || Q.breaks;
          }
          if (r == 0 && breaks) merge_cracks(s, parts);
          const bool mv = top.outdated(K.skin);
          if (bad || mv || t + 1 == todo) {
            if (r == 0) {
              taken = t + 1;
              moved = mv;
              failed = bad;
              if (team > 1) update_speeds(s.thread_speed, plan, inputs, busy_s);
            }
            break;
          }
          // Every kBalanceInterval steps, new ranges by the speeds measured since the last
          if (team > 1 && (t + 1) % kBalanceInterval == 0) {
            if (r == 0) {
              update_speeds(s.thread_speed, plan, inputs, busy_s);
              std::fill(busy_s.begin(), busy_s.end(), 0.0);
              std::vector<Range> next = try_plan(K, inputs.reach, inputs.cum, team, s.thread_speed);
              if (!next.empty() && next != plan) {
                plan = std::move(next);
                use_mailbox(K, s, plan, nc, by_j0, mailbox);
              }
            }
            bar.wait(passed);
            g = plan[static_cast<std::size_t>(r)];
          }
        }
      }
    }
    s.contacts.force.resize(nc);  // the mailbox's slots dropped
    s.contacts.torque_j.resize(nc);
    if (failed) {
      const std::int64_t pf = lowest_flagged(K, kSlotBadForce);
      if (pf >= 0) force_fail(s, static_cast<std::size_t>(pf));
      integrate_fail(model, s, static_cast<std::size_t>(lowest_flagged(K, kSlotBadMotion)));
    }
    finish_step(model, s, K);
    done += taken;
    rebuild = moved;
  }
}

std::vector<BlockRange> block_ranges(const Model& model, State& s) {
  const Kernel K = make_kernel(model, s);
  return plan_ranges(K, plan_inputs(K), thread_count(model), s.thread_speed);
}

}  // namespace detail

void contact_forces(const Model& model, State& s) {
  using namespace detail;
  const Kernel K = make_kernel(model, s);
  std::vector<CrackRecord> cracks;
#pragma omp parallel num_threads(thread_count(model))
  {
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < K.nb; ++b) pack_block(K, b);
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < K.nb; ++b) contact_block(K, b, K.blk + b * kStride);
    if (any_block(K, kSlotBreaks)) {
#pragma omp single
      for (std::size_t b = 0; b < K.nb; ++b) record_cracks_block(model, K, b, cracks);
    }
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < K.nb; ++b) particle_block(K, b, K.blk + b * kStride, false);
  }
  append_cracks(s, cracks.data(), cracks.data() + cracks.size());
  const std::int64_t pf = lowest_flagged(K, kSlotBadForce);
  if (pf >= 0) force_fail(s, static_cast<std::size_t>(pf));
  sum_walls(s, K);
}

}  // namespace drilos::core
