#pragma once
// Multi-node sweeps on MPI (optional: built when CMake finds MPI, DRILOS_HAVE_MPI).
//
//   mpirun -np N drilos-sweep packing.h5 --config demo --jobs J --out DIR
//   mpirun -np N drilos run --preset demo --out DIR --jobs J
//
// Rank 0 runs the program as without MPI; ranks 1..N−1 wait in Session::serve(). Each sweep
// rank 0 starts sends the settings and the draws still to run (after its resume scan) to
// every rank; rank r runs draws k ≡ r (mod N) of that list, whole simulations on J threads
// of its own, and writes their run files (DIR/runs/, on a file system all ranks share).
// Rank 0 then waits for every rank, reads the others' run files and writes sweep.h5, so the
// file is byte-identical to the thread pool's; a killed job resumes from the run files
// with any number of ranks (or without MPI). Without mpirun (no MPI environment) a Session
// does nothing and everything runs as before.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drilos/core/drainage_run.hpp"

namespace drilos::pipeline {

struct SweepSettings;
struct SweepOptions;

namespace mpi {

bool built_with_mpi();

// One per process, first thing in main: initialises MPI when launched by mpirun / srun.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();  // rank 0: releases the serving ranks; then MPI_Finalize
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  bool root() const { return rank_ == 0; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Ranks > 0: run shares of sweeps until rank 0 is done; returns the exit code.
  int serve();

 private:
  int rank_ = 0, size_ = 1;
  bool active_ = false;
};

int rank();  // 0 without a session
int size();  // 1 without a session

// Hooks of run_sweep on rank 0. share_draws: sends the sweep and `todo` to every rank and
// returns rank 0's share (all of todo with one rank). collect_shares: waits for every other
// rank, appends their errors to `errors` and returns how many simulations they ran.
std::vector<std::size_t> share_draws(const std::vector<std::size_t>& todo, const core::SimulationSettings& sim,
                                     const SweepSettings& s, const std::string& identity,
                                     const SweepOptions& options);
std::int64_t collect_shares(std::vector<std::string>& errors);

}  // namespace mpi
}  // namespace drilos::pipeline
