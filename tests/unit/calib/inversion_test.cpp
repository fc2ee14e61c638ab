// Inversion: a table of surrogate problems with known optima (NLopt testfuncs style),
// smooth and piecewise constant, the three-run calibration, identifiability, bad input.
#include "drilos/calib/inversion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "drilos/base/error.hpp"

using namespace drilos::calib;

namespace {

constexpr double kPi = std::numbers::pi;

// A surrogate whose outputs are 1 + g_m(x) with g_m >= 0: against the target (1, 1, 1)
// Eq. 8 is (g_a + g_b + g_c) / 3, a classic test function with a known minimum 0.
struct TestProblem {
  std::string name;
  std::vector<ParameterBound> bounds;
  std::function<void(const double*, double*)> f;
  std::vector<std::vector<double>> minima;  // global minimisers (any one is fine)
  std::array<double, 3> target{1, 1, 1};
  double x_tol;       // |x - x*| / (upper - lower) on the search scale
  double of_tol;      // objective at the optimum
};

double branin(double x1, double x2) {
  const double b = 5.1 / (4 * kPi * kPi), c = 5 / kPi, t = 1 / (8 * kPi);
  return std::pow(x2 - b * x1 * x1 + c * x1 - 6, 2) + 10 * (1 - t) * std::cos(x1) + 10;
}

double six_hump(double x1, double x2) {
  return (4 - 2.1 * x1 * x1 + std::pow(x1, 4) / 3) * x1 * x1 + x1 * x2 + (-4 + 4 * x2 * x2) * x2 * x2;
}

// Forest-like staircase: f evaluated at the centre of the grid cell holding x (n cells
// per parameter on its search scale): piecewise constant, with a plateau of OF = 0.
std::function<void(const double*, double*)> staircase(std::function<void(const double*, double*)> f,
                                                      std::vector<ParameterBound> b, int n) {
  return [f, b, n](const double* x, double* y) {
    std::vector<double> q(b.size());
    for (std::size_t i = 0; i < b.size(); ++i) {
      const double lo = b[i].log_scale ? std::log(b[i].lower) : b[i].lower;
      const double hi = b[i].log_scale ? std::log(b[i].upper) : b[i].upper;
      const double v = b[i].log_scale ? std::log(x[i]) : x[i];
      const double cell = std::min(std::floor((v - lo) / (hi - lo) * n), n - 1.0);
      const double centre = lo + (cell + 0.5) * (hi - lo) / n;
      q[i] = b[i].log_scale ? std::exp(centre) : centre;
    }
    f(q.data(), y);
  };
}

// Paper-like power laws: a, b, c of stiffness E [Pa] and bond strength s [Pa].
void power_law(const double* x, double* y) {
  const double e = x[0] / 7.5e6, s = x[1] / 700.0;
  y[0] = 2.3e-5 * std::pow(e, -0.3) * std::pow(s, -1.2);
  y[1] = 1.3e-6 * std::pow(e, -0.5) * std::pow(s, -0.6);
  y[2] = 3.4e-2 * std::pow(e, 0.2) * std::pow(s, -0.9);
}
// Coated-like: coating stiffness E [Pa] and a coating bond strength spanning decades.
void power_law_decades(const double* x, double* y) {
  const double e = x[0] / 1.4e7, s = std::log10(x[1]) / std::log10(5e8);
  y[0] = 4.2e-6 * std::pow(e, -1.1) * std::pow(s, -0.4);
  y[1] = 3.6e-7 * std::pow(e, -0.8) * std::pow(s, -1.5);
  y[2] = 1.4e-2 * std::pow(e, -0.9) * std::pow(s, 0.3);
}

Surrogate make_surrogate(const TestProblem& p) {
  Surrogate s;
  for (const auto& b : p.bounds) s.input_names.push_back(b.name);
  s.output_names = {"a", "b", "c"};
  s.predict = p.f;
  s.source = p.name;
  return s;
}

std::vector<TestProblem> problems() {
  std::vector<TestProblem> t;
  // Rosenbrock (NLopt testfuncs #0): minimum at (1, 1)
  t.push_back({"rosenbrock", {{"x", -2, 2}, {"y", -2, 2}},
               [](const double* x, double* y) {
                 y[0] = 1 + 3 * std::pow(1 - x[0], 2);
                 y[1] = 1 + 300 * std::pow(x[1] - x[0] * x[0], 2);
                 y[2] = 1;
               },
               {{1, 1}}, {1, 1, 1}, 1e-3, 1e-6});
  // Branin (three global minima)
  t.push_back({"branin", {{"x", -5, 10}, {"y", 0, 15}},
               [](const double* x, double* y) {
                 y[0] = 1 + 3 * (branin(x[0], x[1]) - 0.397887357729739);
                 y[1] = 1;
                 y[2] = 1;
               },
               {{-kPi, 12.275}, {kPi, 2.275}, {9.42477796, 2.475}}, {1, 1, 1}, 1e-3, 1e-6});
  // Six-hump camel (two global minima), minimum -1.031628453489877
  t.push_back({"six-hump camel", {{"x", -3, 3}, {"y", -2, 2}},
               [](const double* x, double* y) {
                 y[0] = 1;
                 y[1] = 1 + 3 * (six_hump(x[0], x[1]) + 1.031628453489877);
                 y[2] = 1;
               },
               {{0.08984201, -0.71265640}, {-0.08984201, 0.71265640}}, {1, 1, 1}, 1e-3, 1e-6});
  // Three-parameter smooth map with a unique preimage: q = (a + b) / c, p = a / q, r = b / q
  t.push_back({"smooth 3-d", {{"p", 0.5, 2}, {"q", 1, 3}, {"r", 0.1, 1}},
               [](const double* x, double* y) {
                 y[0] = x[0] * x[1];
                 y[1] = x[1] * x[2];
                 y[2] = x[0] + x[2];
               },
               {{1.23, 2.17, 0.47}}, {1.23 * 2.17, 2.17 * 0.47, 1.23 + 0.47}, 1e-4, 1e-6});
  // Curved 3-d valley with two preimages: p = a / q, r = q / b - 1 and
  // a / q + (q / b - 1)² = c has the roots q = 2.1 and q ≈ 2.154 (found below)
  {
    const double a = 1.2 * 2.1, b = 1.5, c = 1.2 + 0.16;
    auto g = [&](double q) { return a / q + std::pow(q / b - 1, 2) - c; };
    double lo = 2.11, hi = 2.3;  // g(2.11) < 0 < g(2.3)
    for (int i = 0; i < 200; ++i) (g(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
    const double q2 = 0.5 * (lo + hi);
    t.push_back({"curved 3-d valley", {{"p", 0.5, 2}, {"q", 1, 3}, {"r", 0.1, 1}},
                 [](const double* x, double* y) {
                   y[0] = x[0] * x[1];
                   y[1] = x[1] / (1 + x[2]);
                   y[2] = x[0] + x[2] * x[2];
                 },
                 {{1.2, 2.1, 0.4}, {a / q2, q2, q2 / b - 1}}, {a, b, c}, 1e-3, 1e-6});
  }
  // Paper-like matrix stage, the answer at (6.7e6 Pa, 870 Pa)
  {
    TestProblem p{"power law (matrix-like)", {{"stiffness", 6e6, 9e6}, {"bond", 400, 1000}}, power_law,
                  {{6.7e6, 870}}, {}, 1e-4, 1e-7};
    power_law(p.minima[0].data(), p.target.data());
    t.push_back(p);
  }
  // Coated-like stage, bond strength 2e5..1e14 Pa on a log scale, answer (13.6e6, 5e8)
  {
    TestProblem p{"power law (coated-like, log bound)",
                  {{"stiffness", 6e6, 22e6}, {"bond", 2e5, 1e14, true}}, power_law_decades,
                  {{13.6e6, 5e8}}, {}, 1e-4, 1e-7};
    power_law_decades(p.minima[0].data(), p.target.data());
    t.push_back(p);
  }
  // Piecewise-constant (forest-like) versions: OF = 0 on the cell holding the answer
  {
    std::vector<ParameterBound> b{{"stiffness", 6e6, 9e6}, {"bond", 400, 1000}};
    TestProblem p{"staircase power law, 40 x 40 cells", b, staircase(power_law, b, 40), {}, {}, 0.5 / 40, 1e-12};
    const double cell_centre[2] = {6e6 + 10.5 * 3e6 / 40, 400 + 29.5 * 600.0 / 40};
    p.minima = {{cell_centre[0], cell_centre[1]}};
    p.f(cell_centre, p.target.data());
    t.push_back(p);
  }
  {
    std::vector<ParameterBound> b{{"stiffness", 6e6, 22e6}, {"bond", 2e5, 1e14, true}};
    TestProblem p{"staircase power law with log bound, 25 x 25 cells", b, staircase(power_law_decades, b, 25),
                  {}, {}, 0.5 / 25, 1e-12};
    const double u[2] = {17.5 / 25, 6.5 / 25};
    const double x[2] = {6e6 + u[0] * 16e6, std::exp(std::log(2e5) + u[1] * (std::log(1e14) - std::log(2e5)))};
    p.minima = {{x[0], x[1]}};
    p.f(x, p.target.data());
    t.push_back(p);
  }
  return t;
}

}  // namespace

TEST(Inversion, FindsTheKnownOptimumOfEachTestProblem) {
  for (const auto& p : problems()) {
    const auto problem = make_problem(make_surrogate(p), p.bounds, {});
    const InversionResult r = invert(problem, p.target, InversionSettings{});
    // Closest known minimiser, distance on the unit-cube scale
    double best = 1e300;
    for (const auto& m : p.minima) {
      double d = 0;
      for (int i = 0; i < problem.n_free(); ++i)
        d = std::max(d, std::abs(problem.to_unit(i, r.x[static_cast<std::size_t>(i)]) -
                                 problem.to_unit(i, m[static_cast<std::size_t>(i)])));
      best = std::min(best, d);
    }
    std::printf("%-50s OF %.3g, unit distance %.2g, %d evaluations, %.2f ms\n", p.name.c_str(), r.objective, best,
                r.n_evals, 1e3 * r.seconds);
    EXPECT_LE(r.objective, p.of_tol) << p.name;
    EXPECT_LE(best, p.x_tol) << p.name;
    ASSERT_FALSE(r.stages.empty());
    EXPECT_NE(r.stages.front().stop_reason.find(' '), std::string::npos);  // reported in words
  }
}

TEST(Inversion, EveryGlobalAndLocalAlgorithmSolvesTheSmoothPowerLaw) {
  const auto p = problems()[5];
  const auto problem = make_problem(make_surrogate(p), p.bounds, {});
  for (auto g : {GlobalAlgorithm::direct_l, GlobalAlgorithm::crs2, GlobalAlgorithm::mlsl})
    for (auto l : {LocalAlgorithm::sbplx, LocalAlgorithm::nelder_mead, LocalAlgorithm::bobyqa}) {
      InversionSettings s;
      s.global = g;
      s.local = l;
      const auto r = invert(problem, p.target, s);
      EXPECT_LE(r.objective, 1e-6) << to_string(g) << " + " << to_string(l);
      EXPECT_NEAR(r.x[1], 870.0, 0.01) << to_string(g) << " + " << to_string(l);
    }
}

TEST(Inversion, SameSeedGivesTheSameAnswer) {
  const auto p = problems()[7];
  const auto problem = make_problem(make_surrogate(p), p.bounds, {});
  InversionSettings s;
  s.global = GlobalAlgorithm::crs2;
  const auto r1 = invert(problem, p.target, s);
  const auto r2 = invert(problem, p.target, s);
  EXPECT_EQ(r1.x, r2.x);
  EXPECT_EQ(r1.n_evals, r2.n_evals);
}

TEST(Calibration, ThreeRunsRecoverTheAnalyticInverseAtMeanAndPlusMinusSe) {
  // a = k s^-1.2 E^-0.3 etc.: for targets on the surrogate's image the preimage is exact;
  // build mean and se from known parameter triples so every run has OF = 0.
  const auto p = problems()[5];
  const auto problem = make_problem(make_surrogate(p), p.bounds, {});
  double y0[3], yp[3];
  const double x0[2] = {7.0e6, 800.0}, xp[2] = {7.0e6, 800.0};
  power_law(x0, y0);
  power_law(xp, yp);
  MacroParameters emp;
  emp.source = "test";
  emp.treatment = "matrix";
  emp.a = y0[0]; emp.b = y0[1]; emp.c = y0[2];
  emp.se_a = 0.05 * y0[0]; emp.se_b = 0.05 * y0[1]; emp.se_c = 0.05 * y0[2];
  const auto cal = calibrate(problem, emp, InversionSettings{});
  EXPECT_NEAR(cal.runs[0].x[0], 7.0e6, 1.0);
  EXPECT_NEAR(cal.runs[0].x[1], 800.0, 1e-3);
  EXPECT_LT(cal.runs[0].objective, 1e-7);
  // +5 % on all three outputs is off the 2-d image: the optimum is the best compromise,
  // and the +se run must increase a (smaller bond strength) relative to the mean run
  EXPECT_LT(cal.runs[1].x[1], cal.runs[0].x[1]);
  EXPECT_GT(cal.runs[2].x[1], cal.runs[0].x[1]);
  ASSERT_EQ(cal.parameters.size(), 2u);
  const auto& bond = cal.parameters[1];
  const double m = (bond.values[0] + bond.values[1] + bond.values[2]) / 3;
  double ss = 0;
  for (double v : bond.values) ss += (v - m) * (v - m);
  EXPECT_DOUBLE_EQ(bond.mean, m);
  EXPECT_DOUBLE_EQ(bond.cv, std::sqrt(ss / 2) / m);
  EXPECT_GT(bond.cv, 0.0);
}

TEST(Identifiability, FlagsTheParameterTheOutputsDoNotDependOn) {
  // Outputs depend on bond strength only (stiffness importance 0): stiffness is flat
  Surrogate s;
  s.input_names = {"stiffness", "bond"};
  s.output_names = {"y_a", "y_b", "y_c"};
  s.predict = [](const double* x, double* y) {
    y[0] = 2e-5 * std::pow(x[1] / 700, -1.2) * (1 + 1e-4 * (x[0] / 7.5e6 - 1));
    y[1] = 1.3e-6 * std::pow(x[1] / 700, -0.6);
    y[2] = 3.4e-2 * std::pow(x[1] / 700, -0.9);
  };
  const auto problem = make_problem(s, {{"stiffness", 6e6, 9e6}, {"bond", 400, 1000}}, {});
  const auto rep = identifiability(problem, {6.7e6, 870.0}, InversionSettings{});
  ASSERT_EQ(rep.profiles.size(), 2u);
  EXPECT_TRUE(rep.profiles[0].flat);
  EXPECT_FALSE(rep.profiles[1].flat);
  EXPECT_LT(rep.profiles[1].relative_error, 1e-5);
  EXPECT_LT(rep.inversion.objective, 1e-7);
  EXPECT_GT(rep.profiles[1].max_increase, 0.1);
  EXPECT_LT(rep.profiles[0].max_increase, 1e-4);
}

TEST(InversionErrors, EmpiricalZeroInEq8IsAClearError) {
  try {
    objective_eq8({1, 1, 1}, {1, 0, 1});
    FAIL();
  } catch (const drilos::Error& e) {
    EXPECT_NE(std::string(e.what()).find("empirical b"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("non-zero"), std::string::npos) << e.what();
  }
  const auto p = problems()[5];
  const auto problem = make_problem(make_surrogate(p), p.bounds, {});
  EXPECT_THROW(invert(problem, {2e-5, 0.0, 3e-2}, InversionSettings{}), drilos::Error);
  // Hand-computed Eq. 8: (|1.1-1|/1 + |1.8-2|/2 + |2.7-3|/3) / 3 = 0.1
  EXPECT_NEAR(objective_eq8({1.1, 1.8, 2.7}, {1, 2, 3}), 0.1, 1e-15);
  EXPECT_NEAR(objective_eq8({-1.1, 2, 3}, {-1, 2, 3}), 0.1 / 3, 1e-15);
}

TEST(InversionErrors, InvertedBoundsMismatchedNamesAndBadSpecsAreClearErrors) {
  const auto p = problems()[5];
  const auto s = make_surrogate(p);
  auto message = [&](const std::vector<ParameterBound>& b) {
    try {
      make_problem(s, b, {});
    } catch (const drilos::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // Inverted bounds
  std::string m = message({{"stiffness", 9e6, 6e6}, {"bond", 400, 1000}});
  EXPECT_NE(m.find("lower < upper"), std::string::npos) << m;
  // Names other than the surrogate's inputs
  m = message({{"E", 6e6, 9e6}, {"bond", 400, 1000}});
  EXPECT_NE(m.find("stiffness"), std::string::npos) << m;
  EXPECT_NE(m.find("'E'"), std::string::npos) << m;
  // An input without a bound
  m = message({{"bond", 400, 1000}});
  EXPECT_NE(m.find("input 'stiffness'"), std::string::npos) << m;
  // Log scale needs positive bounds
  m = message({{"stiffness", 6e6, 9e6}, {"bond", -1, 1000, true}});
  EXPECT_NE(m.find("log"), std::string::npos) << m;
  // Outputs not called a, b, c
  Surrogate s2 = s;
  s2.output_names = {"p", "q", "r"};
  EXPECT_THROW(make_problem(s2, p.bounds, {}), drilos::Error);
  EXPECT_NO_THROW(make_problem(s2, p.bounds, {}, {"p", "q", "r"}));
  // Bound specs
  const auto b = parse_bound("bond=2e5:1e14:log");
  EXPECT_EQ(b.name, "bond");
  EXPECT_EQ(b.lower, 2e5);
  EXPECT_EQ(b.upper, 1e14);
  EXPECT_TRUE(b.log_scale);
  EXPECT_FALSE(parse_bound("E=6e6:9e6").log_scale);
  EXPECT_THROW(parse_bound("E=6e6"), drilos::Error);
  EXPECT_THROW(parse_bound("E=6e6:abc"), drilos::Error);
  EXPECT_THROW(parse_bound("E=1:2:cubic"), drilos::Error);
}

TEST(InversionErrors, SurrogateFailureStopsTheOptimiserAndNamesTheParameters) {
  auto p = problems()[5];
  Surrogate s = make_surrogate(p);
  s.predict = [](const double* x, double* y) {
    if (x[1] > 900) throw std::runtime_error("leaf table corrupt");
    power_law(x, y);
  };
  const auto problem = make_problem(s, p.bounds, {});
  try {
    invert(problem, p.target, InversionSettings{});
    FAIL() << "expected an error";
  } catch (const drilos::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("leaf table corrupt"), std::string::npos) << m;
    EXPECT_NE(m.find("bond = "), std::string::npos) << m;
    EXPECT_NE(m.find("forced stop"), std::string::npos) << m;
  }
  // A NaN prediction is a failure too
  s.predict = [](const double*, double* y) { y[0] = y[1] = y[2] = std::nan(""); };
  EXPECT_THROW(invert(make_problem(s, p.bounds, {}), p.target, InversionSettings{}), drilos::Error);
}

TEST(InversionProblem, FixedInputsAreHeldAndLogScaleMapsDecadesUniformly) {
  Surrogate s;
  s.input_names = {"matrix_bond", "coating_bond"};
  s.output_names = {"a", "b", "c"};
  s.predict = [](const double* x, double* y) { y[0] = x[0]; y[1] = x[1]; y[2] = 1; };
  const auto problem = make_problem(s, {{"coating_bond", 2e5, 1e14, true}}, {{"matrix_bond", 870.0}});
  EXPECT_NEAR(problem.to_value(0, 0.5), std::sqrt(2e5 * 1e14), 1e-3 * std::sqrt(2e5 * 1e14));
  EXPECT_NEAR(problem.to_unit(0, 2e5), 0.0, 1e-15);
  EXPECT_NEAR(problem.to_unit(0, 1e14), 1.0, 1e-15);
  const auto y = problem.predict({5e8});
  EXPECT_EQ(y[0], 870.0);
  EXPECT_EQ(y[1], 5e8);
}

TEST(Inversion, TargetOutsideTheSurrogateRangeEndsOnTheBoundWithAWarning) {
  // The power law's target at bond strength 1500 Pa, searched within 400..1000 Pa
  const auto p = problems()[5];
  const auto problem = make_problem(make_surrogate(p), p.bounds, {});
  std::array<double, 3> target{};
  const double outside[2] = {7e6, 1500.0};
  power_law(outside, target.data());
  const auto r = invert(problem, target, InversionSettings{});
  EXPECT_NEAR(r.x[1], 1000.0, 1.0);
  bool bond_warned = false;
  for (const auto& w : r.warnings) bond_warned = bond_warned || w.find("upper bound of bond") != std::string::npos;
  EXPECT_TRUE(bond_warned);
  // Inside the range: no warning
  const auto ok = invert(problem, p.target, InversionSettings{});
  EXPECT_TRUE(ok.warnings.empty());
}
