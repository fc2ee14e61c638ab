// NLopt inversion of a surrogate (see inversion.hpp). The only file that includes NLopt.
//
// The search runs on the unit cube u ∈ [0,1]^d (each parameter mapped linearly or on a log
// scale), so one set of tolerances and step sizes fits every parameter. Every evaluation
// goes through one objective wrapper that counts, remembers the best point, and turns a
// surrogate failure into a recorded cause plus nlopt_force_stop.
#include "drilos/calib/inversion.hpp"

#include <nlopt.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "format.hpp"

namespace drilos::calib {
namespace {

using detail::num;

std::string lower(std::string s) {
  for (auto& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// State shared by all evaluations of one inversion.
struct Context {
  const InversionProblem* problem = nullptr;
  std::array<double, 3> target{};
  std::vector<double> x;          // scratch: physical parameters
  nlopt_opt current = nullptr;    // the stage running (for force_stop)
  int n_evals = 0;
  int stage_evals = 0;
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> best_u;
  double stage_best = std::numeric_limits<double>::infinity();
  bool failed = false;
  std::string failure;            // cause, with the parameters
};

std::string describe_point(const InversionProblem& p, const std::vector<double>& x) {
  std::string s;
  for (int i = 0; i < p.n_free(); ++i)
    s += (i ? ", " : "") + p.bounds[static_cast<std::size_t>(i)].name + " = " + num(x[static_cast<std::size_t>(i)]);
  return s;
}

// NLopt objective: OF(u); never lets an exception cross into C.
double objective_callback(unsigned n, const double* u, double* grad, void* data) {
  auto* ctx = static_cast<Context*>(data);
  (void)grad;  // derivative-free algorithms only
  ++ctx->n_evals;
  ++ctx->stage_evals;
  try {
    for (unsigned i = 0; i < n; ++i) ctx->x[i] = ctx->problem->to_value(static_cast<int>(i), u[i]);
    const double of = objective_eq8(ctx->problem->predict(ctx->x), ctx->target);
    if (of < ctx->stage_best) ctx->stage_best = of;
    if (of < ctx->best) {
      ctx->best = of;
      ctx->best_u.assign(u, u + n);
    }
    return of;
  } catch (const std::exception& e) {
    // Record the cause and the parameters, stop the optimiser
    ctx->failed = true;
    ctx->failure = "objective failed at " + describe_point(*ctx->problem, ctx->x) + ": " + e.what();
  } catch (...) {
    ctx->failed = true;
    ctx->failure = "objective failed at " + describe_point(*ctx->problem, ctx->x) + ": unknown exception";
  }
  nlopt_force_stop(ctx->current);
  return std::numeric_limits<double>::infinity();
}

nlopt_algorithm to_nlopt(GlobalAlgorithm a) {
  switch (a) {
    case GlobalAlgorithm::direct_l: return NLOPT_GN_DIRECT_L;
    case GlobalAlgorithm::crs2: return NLOPT_GN_CRS2_LM;
    case GlobalAlgorithm::mlsl: return NLOPT_G_MLSL_LDS;
  }
  return NLOPT_GN_DIRECT_L;
}

nlopt_algorithm to_nlopt(LocalAlgorithm a) {
  switch (a) {
    case LocalAlgorithm::sbplx: return NLOPT_LN_SBPLX;
    case LocalAlgorithm::nelder_mead: return NLOPT_LN_NELDERMEAD;
    case LocalAlgorithm::bobyqa: return NLOPT_LN_BOBYQA;
  }
  return NLOPT_LN_SBPLX;
}

// RAII for nlopt_opt.
struct Opt {
  nlopt_opt o;
  Opt(nlopt_algorithm alg, unsigned n) : o(nlopt_create(alg, n)) {
    if (!o) throw Error("NLopt: cannot create optimiser (out of memory)");
  }
  ~Opt() { nlopt_destroy(o); }
  Opt(const Opt&) = delete;
  Opt& operator=(const Opt&) = delete;
};

// Runs one stage from u (in/out); returns its report.
StageReport run_stage(Context& ctx, nlopt_opt opt, const std::string& name, std::vector<double>& u,
                      double stopval) {
  const unsigned n = static_cast<unsigned>(u.size());
  const std::vector<double> lo(n, 0.0), hi(n, 1.0);
  nlopt_set_lower_bounds(opt, lo.data());
  nlopt_set_upper_bounds(opt, hi.data());
  nlopt_set_min_objective(opt, objective_callback, &ctx);
  nlopt_set_stopval(opt, stopval);
  ctx.current = opt;
  ctx.stage_evals = 0;
  ctx.stage_best = std::numeric_limits<double>::infinity();
  double f = 0;
  const nlopt_result code = nlopt_optimize(opt, u.data(), &f);
  StageReport r;
  r.stage = name;
  r.nlopt_code = static_cast<int>(code);
  r.stop_reason = nlopt_code_to_words(code);
  r.n_evals = ctx.stage_evals;
  r.objective = ctx.stage_best;
  ctx.current = nullptr;
  if (ctx.failed) throw Error("inversion (" + ctx.problem->surrogate.source + "), " + name + ": " + ctx.failure +
                              "; NLopt stopped: " + r.stop_reason);
  if (code == NLOPT_INVALID_ARGS || code == NLOPT_OUT_OF_MEMORY)
    throw Error("inversion (" + ctx.problem->surrogate.source + "), " + name + ": NLopt " + r.stop_reason);
  return r;
}

}  // namespace

std::string nlopt_code_to_words(int code) {
  switch (code) {
    case NLOPT_SUCCESS: return "success (generic)";
    case NLOPT_STOPVAL_REACHED: return "objective reached stopval";
    case NLOPT_FTOL_REACHED: return "objective changed by less than ftol";
    case NLOPT_XTOL_REACHED: return "parameters changed by less than xtol";
    case NLOPT_MAXEVAL_REACHED: return "evaluation budget (maxeval) used up";
    case NLOPT_MAXTIME_REACHED: return "time budget (maxtime) used up";
    case NLOPT_FAILURE: return "failure (generic)";
    case NLOPT_INVALID_ARGS: return "invalid arguments (bounds, algorithm or settings)";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited progress (result is still usable)";
    case NLOPT_FORCED_STOP: return "forced stop (the objective failed)";
    default: return "unknown NLopt code " + std::to_string(code);
  }
}

ParameterBound parse_bound(const std::string& spec) {
  const auto eq = spec.find('=');
  auto bad = [&](const std::string& why) -> ParameterBound {
    fail("bound '" + spec + "'", "", why, "name=lower:upper or name=lower:upper:log");
  };
  if (eq == std::string::npos || eq == 0) return bad("no 'name='");
  ParameterBound b;
  b.name = spec.substr(0, eq);
  std::vector<std::string> parts;
  std::string rest = spec.substr(eq + 1), part;
  std::istringstream in(rest);
  while (std::getline(in, part, ':')) parts.push_back(part);
  if (parts.size() < 2 || parts.size() > 3) return bad(std::to_string(parts.size()) + " ':'-separated fields");
  auto number = [&](const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) bad("'" + s + "' is not a finite number");
    return v;
  };
  b.lower = number(parts[0]);
  b.upper = number(parts[1]);
  if (parts.size() == 3) {
    const std::string scale = lower(parts[2]);
    if (scale == "log") b.log_scale = true;
    else if (scale != "lin") bad("scale '" + parts[2] + "'");
  }
  return b;
}

double InversionProblem::to_value(int i, double u) const {
  const ParameterBound& b = bounds[static_cast<std::size_t>(i)];
  u = std::clamp(u, 0.0, 1.0);
  if (b.log_scale) return std::exp(std::log(b.lower) + u * (std::log(b.upper) - std::log(b.lower)));
  return b.lower + u * (b.upper - b.lower);
}

double InversionProblem::to_unit(int i, double value) const {
  const ParameterBound& b = bounds[static_cast<std::size_t>(i)];
  if (b.log_scale) return (std::log(value) - std::log(b.lower)) / (std::log(b.upper) - std::log(b.lower));
  return (value - b.lower) / (b.upper - b.lower);
}

std::array<double, 3> InversionProblem::predict(const std::vector<double>& x) const {
  // Thread-local scratch: the objective is called many times, never allocate twice
  thread_local std::vector<double> in, out;
  in = base_input;
  for (int i = 0; i < n_free(); ++i)
    in[static_cast<std::size_t>(bound_input[static_cast<std::size_t>(i)])] = x[static_cast<std::size_t>(i)];
  out.resize(surrogate.output_names.size());
  surrogate.predict(in.data(), out.data());
  return {out[static_cast<std::size_t>(output_index[0])], out[static_cast<std::size_t>(output_index[1])],
          out[static_cast<std::size_t>(output_index[2])]};
}

InversionProblem make_problem(const Surrogate& surrogate, const std::vector<ParameterBound>& bounds,
                              const std::vector<std::pair<std::string, double>>& fixed,
                              const std::vector<std::string>& outputs) {
  const std::string& src = surrogate.source;
  auto list = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return "{" + s + "}";
  };
  if (!surrogate.predict) fail(src, "surrogate", "no prediction function", "a callable");
  if (bounds.empty()) fail(src, "bounds", "none", "at least one parameter to calibrate");
  InversionProblem p;
  p.surrogate = surrogate;
  p.bounds = bounds;
  const auto& names = surrogate.input_names;
  auto input_of = [&](const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    return -1;
  };
  std::vector<int> role(names.size(), 0);  // 0 unset, 1 bounded, 2 fixed
  p.base_input.assign(names.size(), 0.0);
  // Bounds: valid ranges, names of the surrogate's inputs, each once
  for (const auto& b : bounds) {
    const int i = input_of(b.name);
    if (i < 0) fail(src, "bound '" + b.name + "'", "surrogate inputs " + list(names), "a bound named after one of them");
    if (role[static_cast<std::size_t>(i)] != 0) fail(src, "bound '" + b.name + "'", "given twice", "one bound per input");
    if (!(std::isfinite(b.lower) && std::isfinite(b.upper) && b.lower < b.upper))
      fail(src, "bound '" + b.name + "'", "[" + num(b.lower) + ", " + num(b.upper) + "]", "finite lower < upper");
    if (b.log_scale && !(b.lower > 0))
      fail(src, "bound '" + b.name + "'", "log scale with lower " + num(b.lower), "lower > 0 on a log scale");
    role[static_cast<std::size_t>(i)] = 1;
    p.bound_input.push_back(i);
  }
  // Fixed inputs
  for (const auto& [name, value] : fixed) {
    const int i = input_of(name);
    if (i < 0) fail(src, "fixed '" + name + "'", "surrogate inputs " + list(names), "one of them");
    if (role[static_cast<std::size_t>(i)] != 0) fail(src, "fixed '" + name + "'", "also bounded or fixed twice", "one role per input");
    if (!std::isfinite(value)) fail(src, "fixed '" + name + "'", num(value), "a finite value");
    role[static_cast<std::size_t>(i)] = 2;
    p.base_input[static_cast<std::size_t>(i)] = value;
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (role[i] == 0) {
      std::vector<std::string> given;
      for (const auto& b : bounds) given.push_back(b.name);
      for (const auto& f : fixed) given.push_back(f.first);
      fail(src, "input '" + names[i] + "'", "bounds/fixed for " + list(given),
           "a bound or a fixed value for every surrogate input " + list(names));
    }
  // Outputs a, b, c
  const char* macro[3] = {"a", "b", "c"};
  if (!outputs.empty() && outputs.size() != 3)
    fail(src, "outputs", std::to_string(outputs.size()) + " names", "three (for a, b, c)");
  for (int m = 0; m < 3; ++m) {
    int hit = -1;
    for (std::size_t o = 0; o < surrogate.output_names.size(); ++o) {
      const std::string& on = surrogate.output_names[o];
      const bool match = outputs.empty() ? (on == macro[m] || on == std::string("y_") + macro[m])
                                         : on == outputs[static_cast<std::size_t>(m)];
      if (match) hit = static_cast<int>(o);
    }
    if (hit < 0)
      fail(src, std::string("output for ") + macro[m], "surrogate outputs " + list(surrogate.output_names),
           outputs.empty() ? std::string("one named '") + macro[m] + "' or 'y_" + macro[m] + "' (or name them)"
                           : "'" + outputs[static_cast<std::size_t>(m)] + "'");
    p.output_index[static_cast<std::size_t>(m)] = hit;
  }
  return p;
}

double objective_eq8(const std::array<double, 3>& predicted, const std::array<double, 3>& empirical) {
  const char* macro[3] = {"a", "b", "c"};
  double sum = 0;
  for (int m = 0; m < 3; ++m) {
    const double e = empirical[static_cast<std::size_t>(m)], y = predicted[static_cast<std::size_t>(m)];
    if (!(std::isfinite(e) && e != 0.0))
      fail("", std::string("Eq. 8: empirical ") + macro[m], num(e), "a finite, non-zero value (it divides)");
    if (!std::isfinite(y)) fail("", std::string("Eq. 8: predicted ") + macro[m], num(y), "a finite value");
    sum += std::abs(y - e) / std::abs(e);  // seed Eq. 8
  }
  return sum / 3.0;
}

GlobalAlgorithm global_algorithm_from_string(const std::string& name) {
  const std::string n = lower(name);
  if (n == "direct_l" || n == "direct-l") return GlobalAlgorithm::direct_l;
  if (n == "crs2") return GlobalAlgorithm::crs2;
  if (n == "mlsl") return GlobalAlgorithm::mlsl;
  fail("", "global algorithm", "'" + name + "'", "direct_l, crs2 or mlsl");
}

LocalAlgorithm local_algorithm_from_string(const std::string& name) {
  const std::string n = lower(name);
  if (n == "sbplx") return LocalAlgorithm::sbplx;
  if (n == "nelder_mead" || n == "nelder-mead") return LocalAlgorithm::nelder_mead;
  if (n == "bobyqa") return LocalAlgorithm::bobyqa;
  fail("", "local algorithm", "'" + name + "'", "sbplx, nelder_mead or bobyqa");
}

const char* to_string(GlobalAlgorithm a) {
  switch (a) {
    case GlobalAlgorithm::direct_l: return "DIRECT-L";
    case GlobalAlgorithm::crs2: return "CRS2";
    case GlobalAlgorithm::mlsl: return "MLSL";
  }
  return "?";
}

const char* to_string(LocalAlgorithm a) {
  switch (a) {
    case LocalAlgorithm::sbplx: return "Sbplx";
    case LocalAlgorithm::nelder_mead: return "Nelder-Mead";
    case LocalAlgorithm::bobyqa: return "BOBYQA";
  }
  return "?";
}

InversionResult invert(const InversionProblem& problem, const std::array<double, 3>& target,
                       const InversionSettings& settings) {
  const auto t_begin = std::chrono::steady_clock::now();
  const std::clock_t c_begin = std::clock();
  const unsigned d = static_cast<unsigned>(problem.n_free());
  // Validate the target once (Eq. 8 divides by it) and the budgets
  objective_eq8(target, target);
  if (settings.global_max_evals < 1 || settings.local_max_evals < 1 || settings.n_restarts < 0)
    fail("", "inversion settings", "global/local budgets " + std::to_string(settings.global_max_evals) + "/" +
                                       std::to_string(settings.local_max_evals) + ", restarts " +
                                       std::to_string(settings.n_restarts),
         "budgets >= 1 and restarts >= 0");
  Context ctx;
  ctx.problem = &problem;
  ctx.target = target;
  ctx.x.assign(d, 0.0);
  InversionResult res;
  res.target = target;
  // NLopt's own random stream (CRS2, MLSL) from the seed
  nlopt_srand(static_cast<unsigned long>(settings.seed));

  // Global stage on the unit cube, from its centre
  std::vector<double> u(d, 0.5);
  {
    Opt g(to_nlopt(settings.global), d);
    nlopt_set_maxeval(g.o, settings.global_max_evals);
    std::unique_ptr<Opt> local_for_mlsl;
    if (settings.global == GlobalAlgorithm::mlsl) {
      local_for_mlsl = std::make_unique<Opt>(to_nlopt(settings.local), d);
      nlopt_set_xtol_rel(local_for_mlsl->o, settings.xtol_rel);
      nlopt_set_ftol_abs(local_for_mlsl->o, settings.ftol_abs);
      nlopt_set_maxeval(local_for_mlsl->o, settings.local_max_evals);
      nlopt_set_local_optimizer(g.o, local_for_mlsl->o);
    }
    res.stages.push_back(run_stage(ctx, g.o, std::string("global ") + to_string(settings.global), u,
                                   settings.stopval));
  }

  // One local stage from `start` with initial simplex size `step`
  auto local_stage = [&](std::vector<double> start, const std::string& name, double step) {
    Opt l(to_nlopt(settings.local), d);
    nlopt_set_maxeval(l.o, settings.local_max_evals);
    nlopt_set_xtol_rel(l.o, settings.xtol_rel);
    nlopt_set_ftol_abs(l.o, settings.ftol_abs);
    nlopt_set_initial_step1(l.o, step);
    res.stages.push_back(run_stage(ctx, l.o, name, start, settings.stopval));
  };
  // Local stages: from the global best, then from seeded random starts
  Rng rng(derive_seed(settings.seed, 0x10ca1));
  const std::string local_name = std::string("local ") + to_string(settings.local);
  for (int r = 0; r <= settings.n_restarts && ctx.best > settings.stopval; ++r) {
    if (r == 0) {
      local_stage(ctx.best_u, local_name + " from the global best", settings.local_initial_step);
    } else {
      std::vector<double> start(d);
      for (auto& s : start) s = rng.uniform();
      local_stage(start, local_name + " from random start " + std::to_string(r), settings.local_initial_step);
    }
  }
  // Polish: restart from the best point with smaller simplices while it still improves
  // (simplex methods stall on the kinks of the absolute values in Eq. 8)
  double step = settings.local_initial_step;
  for (int k = 0; k < settings.n_polish && ctx.best > settings.stopval; ++k) {
    const double before = ctx.best;
    step *= 0.2;
    local_stage(ctx.best_u, local_name + " polish " + std::to_string(k + 1) + " from the best point", step);
    if (!(ctx.best < before - settings.ftol_abs)) break;
  }

  // The best point any evaluation saw
  res.x.resize(d);
  for (unsigned i = 0; i < d; ++i) res.x[i] = problem.to_value(static_cast<int>(i), ctx.best_u[i]);
  res.predicted = problem.predict(res.x);
  res.objective = objective_eq8(res.predicted, target);
  // An optimum on a bound usually means the target lies outside what the surrogate spans
  for (unsigned i = 0; i < d; ++i)
    if (ctx.best_u[i] < 1e-3 || ctx.best_u[i] > 1.0 - 1e-3)
      res.warnings.push_back("optimum on the " + std::string(ctx.best_u[i] < 0.5 ? "lower" : "upper") +
                             " bound of " + problem.bounds[i].name + " (" + num(res.x[i]) +
                             "): the target may lie outside the surrogate's range");
  if (res.objective > 0.1)
    res.warnings.push_back("objective " + num(100 * res.objective) +
                           " % at the optimum: no parameters inside the bounds reproduce the target");
  res.n_evals = ctx.n_evals;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  res.cpu_seconds = static_cast<double>(std::clock() - c_begin) / CLOCKS_PER_SEC;
  return res;
}

CalibrationResult calibrate(const InversionProblem& problem, const MacroParameters& emp,
                            const InversionSettings& settings) {
  const auto t_begin = std::chrono::steady_clock::now();
  const std::clock_t c_begin = std::clock();
  const std::array<double, 3> mean{emp.a, emp.b, emp.c};
  const std::array<double, 3> se{emp.se_a, emp.se_b, emp.se_c};
  for (int m = 0; m < 3; ++m)
    if (!(std::isfinite(se[static_cast<std::size_t>(m)]) && se[static_cast<std::size_t>(m)] >= 0))
      fail(emp.source + "/" + emp.treatment, std::string("se of ") + "abc"[m], num(se[static_cast<std::size_t>(m)]),
           "a standard error >= 0 (the +se and -se runs need it)");
  CalibrationResult out;
  // Mean, upper (mean + se) and lower (mean - se) runs (seed §2.6)
  for (int k = 0; k < 3; ++k) {
    std::array<double, 3> t = mean;
    const double sign = k == 0 ? 0.0 : (k == 1 ? 1.0 : -1.0);
    for (std::size_t m = 0; m < 3; ++m) t[m] = mean[m] + sign * se[m];
    out.runs[static_cast<std::size_t>(k)] = invert(problem, t, settings);
  }
  // Per parameter: the three values, mean, cv (sample sd / mean)
  for (int i = 0; i < problem.n_free(); ++i) {
    ParameterSummary s;
    s.name = problem.bounds[static_cast<std::size_t>(i)].name;
    for (std::size_t k = 0; k < 3; ++k) s.values[k] = out.runs[k].x[static_cast<std::size_t>(i)];
    s.mean = (s.values[0] + s.values[1] + s.values[2]) / 3.0;
    double ss = 0;
    for (double v : s.values) ss += (v - s.mean) * (v - s.mean);
    s.cv = std::sqrt(ss / 2.0) / std::abs(s.mean);
    out.parameters.push_back(s);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  out.cpu_seconds = static_cast<double>(std::clock() - c_begin) / CLOCKS_PER_SEC;
  return out;
}

IdentifiabilityReport identifiability(const InversionProblem& problem, const std::vector<double>& truth,
                                      const InversionSettings& settings, const IdentifiabilitySettings& id) {
  const int d = problem.n_free();
  if (static_cast<int>(truth.size()) != d)
    fail(problem.surrogate.source, "identifiability", std::to_string(truth.size()) + " true values",
         std::to_string(d) + " (one per bound)");
  for (int i = 0; i < d; ++i) {
    const double u = problem.to_unit(i, truth[static_cast<std::size_t>(i)]);
    if (!(u >= 0.0 && u <= 1.0))
      fail(problem.surrogate.source, "identifiability: " + problem.bounds[static_cast<std::size_t>(i)].name,
           num(truth[static_cast<std::size_t>(i)]), "a value inside its bounds");
  }
  if (id.n_profile < 3) fail("", "identifiability: n_profile", std::to_string(id.n_profile), ">= 3");
  IdentifiabilityReport rep;
  // Target: the surrogate's own prediction at the truth
  const auto target = problem.predict(truth);
  rep.inversion = invert(problem, target, settings);
  const auto& x_opt = rep.inversion.x;
  // Profile the objective along each parameter through the optimum
  for (int i = 0; i < d; ++i) {
    ParameterProfile pr;
    const auto ii = static_cast<std::size_t>(i);
    pr.name = problem.bounds[ii].name;
    pr.truth = truth[ii];
    pr.recovered = x_opt[ii];
    pr.relative_error = std::abs(pr.recovered - pr.truth) / std::abs(pr.truth);
    pr.unit_error = std::abs(problem.to_unit(i, pr.recovered) - problem.to_unit(i, pr.truth));
    std::vector<double> x = x_opt;
    int n_flat = 0;
    for (int k = 0; k < id.n_profile; ++k) {
      x[ii] = problem.to_value(i, static_cast<double>(k) / (id.n_profile - 1));
      const double of = objective_eq8(problem.predict(x), target);
      pr.grid.push_back(x[ii]);
      pr.objective.push_back(of);
      pr.max_increase = std::max(pr.max_increase, of - rep.inversion.objective);
      if (of <= rep.inversion.objective + id.flat_tolerance) ++n_flat;
    }
    pr.flat_fraction = static_cast<double>(n_flat) / id.n_profile;
    pr.flat = pr.flat_fraction >= id.flat_threshold;
    rep.profiles.push_back(std::move(pr));
  }
  return rep;
}

}  // namespace drilos::calib

namespace drilos::calib {

double se_objective(const MacroParameters& emp) {
  return objective_eq8({emp.a + emp.se_a, emp.b + emp.se_b, emp.c + emp.se_c}, {emp.a, emp.b, emp.c});
}

}  // namespace drilos::calib
