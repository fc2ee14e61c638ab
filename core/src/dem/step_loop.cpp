// The step scheduler: the order in which the passes of contact_kernel.hpp run over the
// blocks, and on how many threads. steps() fuses stages 2 and 3 (contact forces and
// integration) into one OpenMP parallel region per Verlet list; contact_forces() runs
// stage 2 alone. Fixed block order and per-block partial sums: results do not depend on
// the number of threads.
#include <cstdint>

#include "dem/contact_kernel.hpp"

namespace drilos::core {
namespace detail {
namespace {

void record_cracks(const Model& model, State& s, const Kernel& K) {
  for (std::size_t b = 0; b < K.nb; ++b) record_cracks_block(model, s, K, b);
}

// Inside a parallel region (orphaned work-sharing): every block's contacts, then the crack
// records of the bonds broken in them (rare), in block order.
void contact_pass(const Model& model, State& s, const Kernel& K) {
#pragma omp for schedule(static)
  for (std::size_t b = 0; b < K.nb; ++b) contact_block(K, b, K.blk + b * kStride);
  if (any_block(K, kSlotBreaks)) {
#pragma omp single
    record_cracks(model, s, K);
  }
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
  const int nt = thread_count(model);
  bool rebuild = false;
  std::int64_t done = 0;
  while (done < n) {
    update_neighbours(model, s, rebuild);
    const Kernel K = make_kernel(model, s);
    const std::int64_t todo = n - done;
    std::int64_t taken = 0;
    bool moved = false, failed = false;
    // One parallel region until the next rebuild: per step a contact pass, the cracks (rare),
    // a particle pass; the master ends step t − 1 (walls, clock) while the contacts of step t
    // run, which read neither. Every thread takes the same decisions from the block slots.
    if (nt == 1) {
      // One thread: one sweep per step over the blocks, each block's contacts then its
      // particles (the pairs of block b are (i, j > i), i in b: they read no particle of an
      // earlier block, and a particle of block b gets all its pairs from blocks ≤ b), so the
      // contact results are used while still in cache. Same arithmetic as the two passes.
      for (std::size_t b = 0; b < K.nb; ++b) pack_block(K, b);
      for (std::int64_t t = 0; t < todo; ++t) {
        if (t > 0) finish_step(model, s, K);
        for (std::size_t b = 0; b < K.nb; ++b) {
          double* part = K.blk + b * kStride;
          contact_block(K, b, part);
          record_cracks_block(model, s, K, b);
          advance_block(K, b, part);
        }
        const bool bad = step_failed(K);
        moved = list_outdated(K);
        taken = t + 1;
        failed = bad;
        if (bad || moved) break;
      }
    } else
#pragma omp parallel num_threads(nt)
    {
#pragma omp for schedule(static)
      for (std::size_t b = 0; b < K.nb; ++b) pack_block(K, b);
      for (std::int64_t t = 0; t < todo; ++t) {
#pragma omp master
        if (t > 0) finish_step(model, s, K);
        contact_pass(model, s, K);
#pragma omp for schedule(static)
        for (std::size_t b = 0; b < K.nb; ++b) advance_block(K, b, K.blk + b * kStride);
        const bool bad = step_failed(K);
        const bool mv = list_outdated(K);
        if (bad || mv || t + 1 == todo) {
#pragma omp master
          {
            taken = t + 1;
            moved = mv;
            failed = bad;
          }
          break;
        }
      }
    }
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

}  // namespace detail

void contact_forces(const Model& model, State& s) {
  using namespace detail;
  const Kernel K = make_kernel(model, s);
#pragma omp parallel num_threads(thread_count(model))
  {
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < K.nb; ++b) pack_block(K, b);
    contact_pass(model, s, K);
#pragma omp for schedule(static)
    for (std::size_t b = 0; b < K.nb; ++b) particle_block(K, b, K.blk + b * kStride, false);
  }
  const std::int64_t pf = lowest_flagged(K, kSlotBadForce);
  if (pf >= 0) force_fail(s, static_cast<std::size_t>(pf));
  sum_walls(s, K);
}

}  // namespace drilos::core
