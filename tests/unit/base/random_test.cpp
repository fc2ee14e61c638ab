#include <gtest/gtest.h>

#include <cmath>

#include "drilos/base/hash.hpp"
#include "drilos/base/random.hpp"

using namespace drilos;

TEST(Rng, SameSeedSameStreamDifferentSeedDifferent) {
  Rng a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) {
    const auto x = a();
    EXPECT_EQ(x, b());
    (void)c;
  }
  EXPECT_NE(Rng(7)(), Rng(8)());
}

TEST(Rng, UniformAndNormalMoments) {
  Rng r(1);
  const int n = 200000;
  double s = 0, s2 = 0, ns = 0, ns2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    s += u; s2 += u * u;
    const double z = r.normal();
    ns += z; ns2 += z * z;
  }
  EXPECT_NEAR(s / n, 0.5, 0.005);
  EXPECT_NEAR(s2 / n - 0.25, 1.0 / 12.0, 0.002);
  EXPECT_NEAR(ns / n, 0.0, 0.01);
  EXPECT_NEAR(ns2 / n, 1.0, 0.01);
}

TEST(Rng, WeibullMeanIsGammaOfOnePlusInverseShape) {
  Rng r(3);
  const double k = 1.5;
  const int n = 200000;
  double s = 0;
  for (int i = 0; i < n; ++i) s += r.weibull(k);
  EXPECT_NEAR(s / n, std::tgamma(1.0 + 1.0 / k), 0.01);
}

TEST(Hasher, DiffersOnOneBit) {
  Hasher a, b;
  double x = 1.0, y = std::nextafter(1.0, 2.0);
  a.value(x);
  b.value(y);
  EXPECT_NE(a.digest(), b.digest());
}
