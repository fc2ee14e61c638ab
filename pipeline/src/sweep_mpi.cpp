// Multi-node sweeps on MPI (see sweep_mpi.hpp). Without DRILOS_HAVE_MPI: one rank, no-ops.
// Only the main thread of a rank calls MPI (MPI_THREAD_FUNNELED); the simulations run on
// the sweep's own threads.
#include "drilos/pipeline/sweep_mpi.hpp"

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "drilos/base/error.hpp"
#include "drilos/base/toml_config.hpp"
#include "drilos/core/packing_input.hpp"
#include "drilos/pipeline/sweep.hpp"

#ifdef DRILOS_HAVE_MPI
#include <mpi.h>
#endif

namespace drilos::pipeline::mpi {
namespace {

int g_rank = 0, g_size = 1;

#ifdef DRILOS_HAVE_MPI
// Launched by mpirun / srun (else MPI is left alone: a plain run needs no MPI runtime)
bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

void bcast_string(std::string& s) {
  unsigned long long len = s.size();
  MPI_Bcast(&len, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  s.resize(static_cast<std::size_t>(len));
  if (len > 0) MPI_Bcast(s.data(), static_cast<int>(len), MPI_CHAR, 0, MPI_COMM_WORLD);
}

// Length-prefixed fields: "<bytes>:<text>" each
std::string pack(const std::vector<std::string>& fields) {
  std::string out;
  for (const auto& f : fields) out += std::to_string(f.size()) + ":" + f;
  return out;
}
std::vector<std::string> unpack(const std::string& msg) {
  std::vector<std::string> fields;
  std::size_t at = 0;
  while (at < msg.size()) {
    const std::size_t colon = msg.find(':', at);
    const std::size_t len = std::stoull(msg.substr(at, colon - at));
    fields.push_back(msg.substr(colon + 1, len));
    at = colon + 1 + len;
  }
  return fields;
}

// Every rank's (number run, error) to rank 0
std::vector<std::string> gather_reports(const std::string& mine) {
  int len = static_cast<int>(mine.size());
  std::vector<int> lens(static_cast<std::size_t>(g_size)), offs(static_cast<std::size_t>(g_size));
  MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < g_size; ++r) offs[r] = total, total += lens[r];
  std::string all(static_cast<std::size_t>(g_rank == 0 ? total : 0), '\0');
  MPI_Gatherv(mine.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  if (g_rank == 0)
    for (int r = 0; r < g_size; ++r) out.push_back(all.substr(offs[r], lens[r]));
  return out;
}

// Rank > 0: one share of a sweep; returns "<n run>\n<error or empty>"
std::string run_share(const std::vector<std::string>& f) {
  // Fields: packing source, packing hash, sweep dir, quiet, simulation TOML, sweep TOML,
  // identity, then the draws
  try {
    if (f.size() < 7) throw Error("MPI rank " + std::to_string(g_rank) + ": malformed sweep message");
    const std::filesystem::path packing_path = f[0];
    const std::string where = "MPI rank " + std::to_string(g_rank) + ": " + packing_path.string();
    if (core::file_hash(packing_path) != f[1])
      fail(where, "packing hash", core::file_hash(packing_path),
           f[1] + " (rank 0's; every rank must see the same files)");
    auto doc = ConfigFile::parse(f[4] + "\n" + f[5], "sweep settings from rank 0");
    core::SimulationSettings sim;
    core::read_simulation_settings(doc, sim);
    const SweepSettings s = read_sweep_settings(doc.table("sweep"));
    std::vector<std::size_t> share;
    for (std::size_t k = 7 + static_cast<std::size_t>(g_rank); k < f.size(); k += static_cast<std::size_t>(g_size))
      share.push_back(std::stoull(f[k]));
    core::SimulationSettings one = sim;
    one.dem.n_threads = 1;
    if (sweep_identity(one, s, f[1]) != f[6])
      fail(where, "sweep identity", sweep_identity(one, s, f[1]), f[6] + " (rank 0's settings did not arrive intact)");
    const auto packing = core::load_packing(packing_path);
    SweepOptions o{.sweep_dir = f[2], .packing_hash = f[1], .packing_source = f[0], .quiet = f[3] == "1"};
    o.assigned = &share;
    const SweepResult r = run_sweep(packing, sim, s, o);
    return std::to_string(r.n_run_now) + "\n";
  } catch (const std::exception& e) {
    return "0\n" + std::string(e.what());
  }
}
#endif

}  // namespace

bool built_with_mpi() {
#ifdef DRILOS_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Session::Session(int& argc, char**& argv) {
#ifdef DRILOS_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  g_rank = rank_;
  g_size = size_;
  active_ = true;
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef DRILOS_HAVE_MPI
  if (!active_) return;
  if (rank_ == 0 && size_ > 1) {
    std::string stop = "stop";
    bcast_string(stop);
  }
  MPI_Finalize();
  g_rank = 0;
  g_size = 1;
#endif
}

int Session::serve() {
#ifdef DRILOS_HAVE_MPI
  for (;;) {
    std::string msg;
    bcast_string(msg);
    if (msg == "stop") return 0;
    const std::string report = run_share(unpack(msg));
    (void)gather_reports(report);
  }
#else
  return 0;
#endif
}

int rank() { return g_rank; }
int size() { return g_size; }

std::vector<std::size_t> share_draws(const std::vector<std::size_t>& todo, const core::SimulationSettings& sim,
                                     const SweepSettings& s, const std::string& identity,
                                     const SweepOptions& options) {
  if (g_size == 1) return todo;
#ifdef DRILOS_HAVE_MPI
  std::vector<std::string> f = {options.packing_source, options.packing_hash, options.sweep_dir.string(),
                                options.quiet ? "1" : "0", core::settings_toml(sim), sweep_settings_toml(s),
                                identity};
  for (std::size_t i : todo) f.push_back(std::to_string(i));
  std::string msg = pack(f);
  bcast_string(msg);
#else
  (void)sim, (void)s, (void)identity, (void)options;
#endif
  std::vector<std::size_t> mine;
  for (std::size_t k = 0; k < todo.size(); k += static_cast<std::size_t>(g_size)) mine.push_back(todo[k]);
  return mine;
}

std::int64_t collect_shares(std::vector<std::string>& errors) {
  if (g_size == 1) return 0;
  std::int64_t n_run = 0;
#ifdef DRILOS_HAVE_MPI
  const auto reports = gather_reports("0\n");
  for (int r = 1; r < g_size; ++r) {
    const std::string& rep = reports[r];
    const std::size_t nl = rep.find('\n');
    n_run += std::stoll(rep.substr(0, nl));
    const std::string err = nl == std::string::npos ? "" : rep.substr(nl + 1);
    if (!err.empty()) errors.push_back(err);
  }
#else
  (void)errors;
#endif
  return n_run;
}

}  // namespace drilos::pipeline::mpi
