#pragma once
// Surrogate inversion (seed §2.6, Eq. 8; docs/physics.md §8): find the micro parameters whose
// surrogate prediction of the macro parameters (a, b, c) matches the empirical ones,
//   OF(x) = (1/3) Σ_{m ∈ {a,b,c}} |m_pred(x) - m_emp| / |m_emp|,
// over a box of parameter bounds (each linear or logarithmic). The surrogate (a random
// forest) is piecewise constant, so the search is derivative-free: a global NLopt stage
// (DIRECT-L, CRS2 or MLSL) on the unit cube, then local stages (Sbplx, Nelder-Mead or
// BOBYQA) from the global best and from seeded random starts; the best point seen by any
// evaluation is the answer. NLopt stays inside inversion.cpp.
//
//   drilos::calib::Surrogate s{.input_names = {"x1","x2"}, .output_names = {"a","b","c"},
//                              .predict = [&](const double* x, double* y) { ... }};
//   auto problem = drilos::calib::make_problem(s, bounds, {});
//   auto r = drilos::calib::invert(problem, {a_emp, b_emp, c_emp}, settings);
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "drilos/calib/empirical.hpp"

namespace drilos::calib {

// Any model x[n_inputs] -> y[n_outputs] (forest, analytic test function). May throw.
struct Surrogate {
  std::vector<std::string> input_names;
  std::vector<std::string> output_names;
  std::function<void(const double* x, double* y)> predict;
  std::string source = "surrogate";  // file or name, for messages
};

// One micro parameter's search range [lower, upper] in its own unit; log_scale searches
// ln(x) uniformly (for ranges spanning decades, e.g. coating bond strength 2e5..1e14 Pa).
struct ParameterBound {
  std::string name;
  double lower = 0;
  double upper = 0;
  bool log_scale = false;
};
// "name=lower:upper" or "name=lower:upper:log" (or ":lin"); throws on bad syntax.
ParameterBound parse_bound(const std::string& spec);

// The surrogate tied to the bounds: which surrogate input each bound drives, which inputs
// are held fixed, which outputs are a, b, c. Built once, validated (make_problem).
struct InversionProblem {
  Surrogate surrogate;
  std::vector<ParameterBound> bounds;   // the free parameters, in search order
  std::vector<int> bound_input;         // surrogate input index of each bound
  std::vector<double> base_input;       // full input vector; fixed inputs set, free ones overwritten
  std::array<int, 3> output_index{};    // surrogate outputs holding a, b, c
  int n_free() const { return static_cast<int>(bounds.size()); }
  // Unit-cube coordinate u in [0,1]^d -> parameter value (linear or log) and back.
  double to_value(int i, double u) const;
  double to_unit(int i, double value) const;
  // Predicted (a, b, c) at the free parameter values x (physical units).
  std::array<double, 3> predict(const std::vector<double>& x) const;
};

// Validates names and bounds: every bound names a surrogate input (once), every input is
// either bounded or fixed, lower < upper (and > 0 on a log scale), and the outputs a, b, c
// are found: `outputs` names them, else each of "a","b","c" matches an output named m or
// "y_" + m. Throws drilos::Error naming the surrogate source and the offending name.
InversionProblem make_problem(const Surrogate& surrogate, const std::vector<ParameterBound>& bounds,
                              const std::vector<std::pair<std::string, double>>& fixed,
                              const std::vector<std::string>& outputs = {});

// Eq. 8. Throws when an empirical value is 0 or not finite, or a prediction is not finite.
double objective_eq8(const std::array<double, 3>& predicted, const std::array<double, 3>& empirical);

enum class GlobalAlgorithm { direct_l, crs2, mlsl };
enum class LocalAlgorithm { sbplx, nelder_mead, bobyqa };
GlobalAlgorithm global_algorithm_from_string(const std::string& name);  // "direct_l"|"crs2"|"mlsl"
LocalAlgorithm local_algorithm_from_string(const std::string& name);    // "sbplx"|"nelder_mead"|"bobyqa"
const char* to_string(GlobalAlgorithm a);
const char* to_string(LocalAlgorithm a);

struct InversionSettings {
  GlobalAlgorithm global = GlobalAlgorithm::direct_l;
  // Nelder-Mead by default: on the kinks of Eq. 8's absolute values Sbplx stalls in 3-d
  // (OF 3e-6 against 1e-8, tests/unit/calib/inversion_test.cpp)
  LocalAlgorithm local = LocalAlgorithm::nelder_mead;
  int global_max_evals = 1500;     // budget of the global stage (its usual stopping rule)
  int local_max_evals = 400;       // budget of each local stage
  int n_restarts = 4;              // local stages from seeded random starts (besides the global best)
  int n_polish = 3;                // restarts from the best point with 5x smaller simplices
  double local_initial_step = 0.05;  // [unit cube] initial simplex size of the local stages
  double xtol_rel = 1e-7;          // local stop: relative parameter change (unit cube)
  double ftol_abs = 1e-12;         // local stop: objective change
  double stopval = 0.0;            // stop every stage once OF <= stopval
  std::uint64_t seed = 2;          // NLopt's random stream (CRS2, MLSL) and the restarts
};

// What one NLopt stage did and why it stopped.
struct StageReport {
  std::string stage;       // "global DIRECT-L", "local Sbplx from global best", ...
  int nlopt_code = 0;      // nlopt_result
  std::string stop_reason; // the code in words
  int n_evals = 0;
  double objective = 0;    // best OF of the stage
};

struct InversionResult {
  std::vector<double> x;               // best parameters (physical units, bounds order)
  double objective = 0;                // OF at x (Eq. 8)
  std::array<double, 3> predicted{};   // (a, b, c) at x
  std::array<double, 3> target{};      // (a, b, c) inverted
  int n_evals = 0;
  double seconds = 0;                  // wall time [s]
  double cpu_seconds = 0;              // processor time of this process [s]
  std::vector<std::string> warnings;    // e.g. the optimum on a bound (target outside the range?)
  std::vector<StageReport> stages;
};

// Minimises Eq. 8. Throws drilos::Error if the surrogate throws or returns a non-finite
// value (the optimiser is force-stopped; the message names the parameters and the cause),
// or if NLopt reports invalid arguments or out of memory.
InversionResult invert(const InversionProblem& problem, const std::array<double, 3>& target,
                       const InversionSettings& settings);

// The paper's three runs: empirical mean, mean + se, mean - se, and per parameter the three
// values, their mean and coefficient of variation (sample sd over the three / mean).
struct ParameterSummary {
  std::string name;
  std::array<double, 3> values{};  // mean run, +se run, -se run
  double mean = 0;
  double cv = 0;                   // [-]
};
struct CalibrationResult {
  std::array<InversionResult, 3> runs;  // mean, +se, -se
  std::vector<ParameterSummary> parameters;
  double seconds = 0;      // wall time of the three runs [s]
  double cpu_seconds = 0;  // processor time [s]
};
CalibrationResult calibrate(const InversionProblem& problem, const MacroParameters& empirical,
                            const InversionSettings& settings);

// Identifiability: invert the surrogate's own prediction at `truth` and profile the
// objective along each parameter through the optimum.
struct ParameterProfile {
  std::string name;
  double truth = 0, recovered = 0;
  double relative_error = 0;       // |recovered - truth| / |truth|
  double unit_error = 0;           // |u_recovered - u_truth| (fraction of the search range)
  std::vector<double> grid;        // parameter values of the profile [unit]
  std::vector<double> objective;   // OF along the profile, others at the optimum
  double max_increase = 0;         // max OF on the profile - OF at the optimum
  double flat_fraction = 0;        // fraction of the range where OF <= OF* + flat_tolerance
  bool flat = false;               // not identifiable: flat_fraction >= flat_threshold
};
struct IdentifiabilitySettings {
  int n_profile = 41;              // profile points across each range
  // OF increase counted as "no change" [-]. drilos-calibrate uses se_objective() of the
  // empirical row: the change one standard error of the data makes to Eq. 8.
  double flat_tolerance = 0.01;
  double flat_threshold = 0.5;     // flat if OF stays within the tolerance over this fraction
};
// (1/3) Σ se_m / |m| over a, b, c: Eq. 8 between the mean and the mean + se.
double se_objective(const MacroParameters& emp);
struct IdentifiabilityReport {
  InversionResult inversion;
  std::vector<ParameterProfile> profiles;
};
IdentifiabilityReport identifiability(const InversionProblem& problem, const std::vector<double>& truth,
                                      const InversionSettings& settings,
                                      const IdentifiabilitySettings& id = {});

// NLopt result code in words ("parameters changed by less than xtol_rel", ...).
std::string nlopt_code_to_words(int code);

}  // namespace drilos::calib
