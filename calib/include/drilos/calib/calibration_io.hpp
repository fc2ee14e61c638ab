#pragma once
// drilos-calibrate's outputs, TOML (for drilos-simulate) and JSON (for the report), with the
// same content:
//   calibrated        name = value of each micro parameter (the run on the empirical mean)
//   provenance        program, version, forest, empirical file/source/treatment, algorithms,
//                     budgets, seed, wall time
//   target            names ["a","b","c"], mean, se (the empirical values inverted)
//   parameters.<name> lower, upper, log_scale, runs [mean, +se, -se], mean, cv
//   runs.<mean|plus_se|minus_se>  target, predicted, objective (Eq. 8), n_evaluations,
//                     seconds, stages (what each NLopt stage did and why it stopped)
//   identifiability   (if checked) objective, and per parameter truth, recovered,
//                     relative_error, unit_error, max_increase, flat_fraction, flat
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>
#include <string>

#include "drilos/calib/empirical.hpp"
#include "drilos/calib/inversion.hpp"

namespace drilos::calib {

struct CalibrationRecord {
  std::string forest;       // surrogate file
  std::string empirical;    // empirical file
  MacroParameters target;   // the row inverted
  InversionSettings settings;
  const InversionProblem* problem = nullptr;
  const CalibrationResult* result = nullptr;
  const IdentifiabilityReport* identifiability = nullptr;  // optional
};

std::string calibration_toml(const CalibrationRecord& rec);
std::string calibration_json(const CalibrationRecord& rec);
// Both written atomically.
void write_calibration_toml(const std::filesystem::path& path, const CalibrationRecord& rec);
void write_calibration_json(const std::filesystem::path& path, const CalibrationRecord& rec);

}  // namespace drilos::calib

namespace drilos::calib {

// The mean run's parameters as drilos-simulate's --micro file:
//   [materials.<material>]
//   <key> = value            (key: young [Pa] or bond_strength [Pa])
// `map` gives "material.key" per parameter name; a parameter without an entry must itself
// be named "<material>.<key>" (or "materials.<material>.<key>"), else an error names it.
std::string micro_toml(const InversionProblem& problem, const CalibrationResult& result,
                       const std::vector<std::pair<std::string, std::string>>& map);
void write_micro_toml(const std::filesystem::path& path, const InversionProblem& problem,
                      const CalibrationResult& result,
                      const std::vector<std::pair<std::string, std::string>>& map);

}  // namespace drilos::calib
