// Building the model (core/src/dem/model.cpp): validation of bad input, bond strengths
// and their Weibull distribution, bond detection.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "../../support/dem_scenes.hpp"
#include "drilos/base/error.hpp"
#include "drilos/base/random.hpp"
#include "drilos/core/dem.hpp"

using namespace drilos;
using namespace drilos::core;

namespace {

// Message of the drilos::Error thrown by f (empty if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Maximum-likelihood Weibull shape of a sample (scale-free): solves
// Σ x^k ln x / Σ x^k − 1/k − mean(ln x) = 0 by bisection.
double weibull_shape_mle(const std::vector<double>& x) {
  double mean_log = 0.0;
  for (double v : x) mean_log += std::log(v);
  mean_log /= static_cast<double>(x.size());
  const auto g = [&](double k) {
    double a = 0.0, b = 0.0;
    for (double v : x) {
      const double p = std::pow(v, k);
      a += p * std::log(v);
      b += p;
    }
    return a / b - 1.0 / k - mean_log;
  };
  double lo = 0.1, hi = 10.0;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0.0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST(Model, MassInertiaAndBondCrossSectionFromRadii) {
  Packing p = test::two_spheres(1e-3, 2e-3, 2.9e-3);
  p.bonds = {{1, 0, 1.0}};  // given as (1, 0): normalised to (0, 1)
  MaterialParams m;
  m.bond_strength_Pa = 900.0;
  const Model model = make_model(p, {m}, {});
  const double m0 = 2640.0 * 4.0 / 3.0 * std::numbers::pi * 1e-9;
  EXPECT_NEAR(model.mass[0] / m0, 1.0, 1e-14);
  EXPECT_NEAR(model.inertia[1] / (0.4 * model.mass[1] * 4e-6), 1.0, 1e-14);
  ASSERT_EQ(model.n_bonds(), 1u);
  EXPECT_EQ(model.bond_i[0], 0);
  EXPECT_EQ(model.bond_j[0], 1);
  EXPECT_NEAR(model.bond_area[0], std::numbers::pi * 1e-6, 1e-20);  // π min(R1, R2)²
  EXPECT_NEAR(model.bond_tensile_force[0], 900.0 * std::numbers::pi * 1e-6, 1e-15);
  EXPECT_NEAR(model.bond_cohesion_force[0], model.bond_tensile_force[0], 1e-18) << "c defaults to σt";
  EXPECT_NEAR(model.bond_rest_penetration[0], 0.1e-3, 1e-15);
}

TEST(Model, NonCohesiveMaterialGetsNoBonds) {
  Packing p = test::two_spheres(1e-3, 1e-3, 2e-3);
  p.bonds = {{0, 1, 1.0}};
  MaterialParams m;
  m.cohesive = false;
  EXPECT_EQ(make_model(p, {m}, {}).n_bonds(), 0u);
}

TEST(Model, WeibullStrengthsOf1e5BondsHaveNominalMeanAndShape1p5) {
  // 10^5 bonds of a bonded packing drawn by find_bond_pairs from the seed; the model's
  // strengths σ = Fn,max / A: mean within 2 % of σt, ML-fitted shape within 5 % of 1.5
  test::BondedPackingSpec spec;
  spec.n_particles = 23000;
  spec.seed = 5;
  const Packing p = test::bonded_lattice_packing(spec);
  ASSERT_GE(p.bonds.size(), 100000u);
  MaterialParams m;
  m.bond_strength_Pa = 870.0;
  const Model model = make_model(p, {m}, {});
  std::vector<double> sigma(model.n_bonds());
  double mean = 0.0;
  for (std::size_t b = 0; b < sigma.size(); ++b) {
    sigma[b] = model.bond_tensile_force[b] / model.bond_area[b];
    mean += sigma[b];
  }
  mean /= static_cast<double>(sigma.size());
  EXPECT_NEAR(mean / 870.0, 1.0, 0.02);
  EXPECT_NEAR(weibull_shape_mle(sigma) / 1.5, 1.0, 0.05);
  // the ML fit recovers another shape too (the fit is not tuned to 1.5)
  std::vector<double> x(100000);
  Rng rng(9);
  for (double& v : x) v = weibull_strength_factor(rng, 3.0);
  EXPECT_NEAR(weibull_shape_mle(x) / 3.0, 1.0, 0.05);
}

TEST(Model, FindBondPairsBondsOnlyCloseSameAggregatePairs) {
  Packing p;
  p.radius = {1.0, 1.0, 1.0, 1.0};
  p.position = {Vec3(0, 0, 0), Vec3(2.05, 0, 0), Vec3(0, 2.2, 0), Vec3(0, 0, 2.0)};
  p.material = {0, 0, 0, 0};
  p.aggregate = {0, 0, 0, 1};  // sphere 3 touches 0 but belongs to another aggregate
  p.box_lo = Vec3::Constant(-5);
  p.box_hi = Vec3::Constant(5);
  const auto bonds = find_bond_pairs(p, 0.1, 1);
  ASSERT_EQ(bonds.size(), 1u);  // (0,1) gap 0.05 ≤ 0.1; (0,2) gap 0.2 too far
  EXPECT_EQ(bonds[0].i, 0);
  EXPECT_EQ(bonds[0].j, 1);
  EXPECT_EQ(find_bond_pairs(p, 0.1, 1)[0].strength_factor, bonds[0].strength_factor) << "same seed";
  EXPECT_NE(find_bond_pairs(p, 0.1, 2)[0].strength_factor, bonds[0].strength_factor) << "other seed";
  // coating primaries (aggregate −1, material coating) bond with each other
  p.aggregate = {-1, -1, -1, -1};
  p.material = {kCoating, kCoating, kMatrix, kCoating};
  const auto coat = find_bond_pairs(p, 0.1, 1);
  ASSERT_EQ(coat.size(), 2u);
  EXPECT_EQ(coat[1].j, 3);
}

TEST(Model, BadInputNamesTheItemWhatWasFoundAndExpected) {
  const Packing good = test::two_spheres(1e-3, 1e-3, 2e-3);
  {
    Packing p = good;
    p.radius[1] = -1e-3;
    const std::string e = error_of([&] { make_model(p, {MaterialParams{}}); });
    EXPECT_TRUE(contains(e, "particle 1") && contains(e, "radius -0.001") && contains(e, "expected")) << e;
  }
  {
    Packing p = good;
    p.position[0].y() = std::nan("");
    const std::string e = error_of([&] { make_model(p, {MaterialParams{}}); });
    EXPECT_TRUE(contains(e, "particle 0") && contains(e, "non-finite position")) << e;
  }
  {
    Packing p = good;
    p.material[1] = 3;
    const std::string e = error_of([&] { make_model(p, {MaterialParams{}}); });
    EXPECT_TRUE(contains(e, "particle 1") && contains(e, "material id 3")) << e;
  }
  {
    Packing p = good;
    p.bonds = {{1, 1, 1.0}};
    const std::string e = error_of([&] { make_model(p, {MaterialParams{}}); });
    EXPECT_TRUE(contains(e, "bond 0") && contains(e, "itself")) << e;
  }
  {
    Packing p = good;
    p.bonds = {{0, 5, 1.0}};
    EXPECT_TRUE(contains(error_of([&] { make_model(p, {MaterialParams{}}); }), "bond 0"));
    p.bonds = {{0, 1, 1.0}, {1, 0, 1.0}};
    EXPECT_TRUE(contains(error_of([&] { make_model(p, {MaterialParams{}}); }), "twice"));
    p.bonds = {{0, 1, -2.0}};
    EXPECT_TRUE(contains(error_of([&] { make_model(p, {MaterialParams{}}); }), "strength_factor"));
  }
  {
    Packing p = good;
    p.material.pop_back();
    EXPECT_TRUE(contains(error_of([&] { make_model(p, {MaterialParams{}}); }), "material"));
    p = good;
    p.box_hi.x() = p.box_lo.x();
    EXPECT_TRUE(contains(error_of([&] { make_model(p, {MaterialParams{}}); }), "box axis x"));
  }
  {
    MaterialParams m;
    m.young_Pa = 0.0;
    EXPECT_TRUE(contains(error_of([&] { make_model(good, {m}); }), "materials[0].young_Pa"));
    m = MaterialParams{};
    m.friction_deg = 95.0;
    EXPECT_TRUE(contains(error_of([&] { make_model(good, {m}); }), "friction_deg"));
    EXPECT_TRUE(contains(error_of([&] { make_model(good, {}); }), "materials"));
  }
  {
    DemSettings s;
    s.dt_safety = 1.5;
    const std::string e = error_of([&] { make_model(good, {MaterialParams{}}, s); });
    EXPECT_TRUE(contains(e, "DemSettings.dt_safety") && contains(e, "1.5")) << e;
    s = DemSettings{};
    s.local_damping = -0.1;
    EXPECT_TRUE(contains(error_of([&] { make_model(good, {MaterialParams{}}, s); }), "local_damping"));
  }
  EXPECT_EQ(error_of([&] { make_model(good, {MaterialParams{}}); }), "") << "the good packing builds";
}
