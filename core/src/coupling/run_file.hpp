#pragma once
// run.h5, curve.csv and checkpoint.h5 of a drainage run (layouts in README.coupling.md).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "drilos/base/h5.hpp"
#include "drilos/core/drainage_run.hpp"

namespace drilos::core::runfile {

struct RunMeta {
  std::string packing_source, packing_hash, settings_toml, version;
  std::uint64_t packing_seed = 0;
  std::string packing_preset;
  std::int64_t n_particles = 0, n_bonds = 0;
  double initial_height = 0.0;                 // [m]
  std::array<std::int64_t, 4> throat_class_count{};
  bool rigid = false, completed = false, observables = false;
  std::int64_t n_pc_steps = 0;
  std::int64_t settle_steps = 0;               // DEM steps of the initial settling
  bool settle_converged = true;
  std::array<std::int64_t, 4> settle_cracks{};  // broken while settling (cracks_cum order)
  double settle_crack_area = 0.0;               // [m²]
};

// Per-step columns under `group` (one dataset per quantity, unit attribute each).
void write_steps(h5::File& f, const std::string& group, const std::vector<StepRecord>& steps);
std::vector<StepRecord> read_steps(const h5::File& f, const std::string& group);

// run.h5 (atomic).
void write_run_h5(const std::filesystem::path& path, const std::vector<StepRecord>& steps,
                  const RunMeta& meta);

// curve.csv text.
std::string curve_csv(const std::vector<StepRecord>& steps);

}  // namespace drilos::core::runfile
