#pragma once
// Range finding before a sweep (docs/pipe.md § ranges): the paper's micro-parameter
// ranges need not contain the measured response of our packings. Before the sweep, the
// corners and the centre of the ranges are simulated (5 probes); if a target macro parameter
// (mean ± se of a, b or c) lies outside the span of the probes' responses, both ranges are
// widened by `widen_factor` at both ends on a log scale, within the physical limits the
// preset sets, and the new corners are probed, until every target lies inside or the limits
// are reached. The sweep then samples the found ranges. Nothing is silent: ranges.toml holds
// the original and found ranges, every probe and the verdict, and when the targets cannot be
// reached it names the nearest reachable a, b, c (also on the log).
//
// Probes are written one by one (atomically) under dir/probes/, each carrying the identity of
// its packing, settings and parameters, so an interrupted range finding resumes without
// redoing finished probes; ranges.toml is written last. A corner that a widening round
// leaves where it was (both parameters at their limits) is the earlier probe's simulation:
// its record is copied to the new probe's file, not simulated again.
#include <array>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "drilos/calib/empirical.hpp"
#include "drilos/core/drainage_run.hpp"
#include "drilos/pipeline/sweep.hpp"

namespace drilos {
class ConfigTable;
}

namespace drilos::pipeline {

// [sweep.range_finding]
struct RangeFindingSettings {
  bool enabled = false;               // probe and widen before the sweep
  double widen_factor = 10.0;         // [-] each round multiplies upper and divides lower ends by it
  int max_rounds = 3;                 // [-] widening rounds after the first probe round
  // Physical limits of the ranges [Pa] (a decade beyond the paper's ranges by default, and
  // never below what the DEM runs stably: particles down to 1e5 Pa, bonds down to 10 Pa)
  double young_min_Pa = 1e5, young_max_Pa = 9e7;
  double bond_strength_min_Pa = 10.0, bond_strength_max_Pa = 1e15;
  // The probes inside the found ranges (all of them: ranges only widen) are simulations of the
  // sweep's settings: with reuse_probes the sweep takes them as draws and samples that many
  // fewer ([sweep] n_simulations counts them), so the stage runs n_simulations in all. Off by
  // default: the probes sit at the corners of the ranges, where a forest cannot extrapolate,
  // and on the demo they lowered its test R² (matrix b 0.99 → 0.81, coated a 0.99 → 0.69).
  bool reuse_probes = false;
};
// Reads [sweep.range_finding] (missing keys keep their defaults; bad values name the key).
RangeFindingSettings read_range_finding_settings(const ConfigTable& t);
std::string range_finding_toml(const RangeFindingSettings& s);

struct RangeFindingResult {
  MaterialRanges original, found;                  // of the varied material
  std::vector<SimulationRecord> probes;            // every probe, in order (index = probe id)
  std::vector<int> probe_round;                    // round of each probe
  std::array<double, 3> target{}, target_se{};     // a, b, c: mean and se
  std::array<double, 3> span_min{}, span_max{};    // response span of the ok probes (final ranges)
  std::array<bool, 3> inside{};                    // target interval overlaps the span
  bool reached = false;                            // all three inside
  bool at_limits = false;                          // stopped because the limits were reached
  int rounds = 0;                                  // widening rounds done
  std::array<double, 3> nearest{};                 // a, b, c of the probe nearest the target (Eq. 8)
  std::vector<double> nearest_params;              // its micro parameters [Pa]
  double nearest_objective = 0.0;                  // its Eq. 8 objective [-]
};

// Runs (or resumes) the range finding of `sweep.material` against `target`; writes
// dir/probes/probe_NNNNN.h5 and dir/ranges.toml. Progress and the verdict go to `log`.
RangeFindingResult find_ranges(const core::Packing& packing, const core::SimulationSettings& sim,
                               const SweepSettings& sweep, const RangeFindingSettings& rf,
                               const calib::MacroParameters& target, const std::filesystem::path& dir,
                               const std::string& packing_hash, std::ostream& log);
// The found ranges of a finished range finding (dir/ranges.toml), to sample in the sweep.
MaterialRanges read_found_ranges(const std::filesystem::path& ranges_toml);
// The probes of a finished range finding (the n_probes of dir/ranges.toml, from
// dir/probes/), each read back only if it is a simulation of this packing and these
// settings (its identity; else drilos::Error naming the file). Probe k has index k.
std::vector<SimulationRecord> read_probes(const std::filesystem::path& dir, const core::SimulationSettings& sim,
                                          std::int32_t material, const std::string& packing_hash);
// dir/probes/probe_NNNNN.h5 of probe `index`.
std::filesystem::path probe_path(const std::filesystem::path& dir, std::int64_t index);
// The probes (of read_probes) whose parameters lie inside `ranges` of `material`, each
// parameter pair once (a corner at its limits is probed in every round: the first is kept).
std::vector<SimulationRecord> probes_inside(const std::vector<SimulationRecord>& probes, const MaterialRanges& ranges);

}  // namespace drilos::pipeline
