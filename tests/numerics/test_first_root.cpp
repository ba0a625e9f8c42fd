// firstRootFromBelow (lib/atshift/numerics/first_root.hpp) against closed forms: the root to the
// relative tolerance asked for, the first of several from the low end, a root at the low end or
// on a sample, and NaN where there is no sign change or a sample is not finite.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "atshift/numerics/first_root.hpp"

namespace atshift {
namespace {

TEST(FirstRoot, FindsTheRootToTheRelativeToleranceAsked) {
  for (const double tolerance : {1e-3, 1e-8, 1e-13}) {
    const double root = firstRootFromBelow([](double x) { return x * x - 2.0; }, 0.0, 3.0, tolerance);
    EXPECT_LE(std::abs(root - std::sqrt(2.0)), tolerance * std::sqrt(2.0)) << "tolerance " << tolerance;
    const double falling = firstRootFromBelow([](double x) { return std::cos(x); }, 0.2, 3.0, tolerance);
    EXPECT_LE(std::abs(falling - M_PI / 2.0), tolerance * M_PI / 2.0) << "a falling function, tolerance " << tolerance;
  }
}

TEST(FirstRoot, IsTheFirstOfSeveralFromTheLowEnd) {
  EXPECT_NEAR(firstRootFromBelow([](double x) { return std::sin(x); }, 0.5, 10.0, 1e-12), M_PI, 1e-11);
  EXPECT_NEAR(firstRootFromBelow([](double x) { return (x - 1.0) * (x - 2.0) * (x - 3.0); }, 0.0, 4.0, 1e-12), 1.0,
              1e-11);
  // Below zero the relative stop never holds: the bracket is halved to the end (200 times).
  EXPECT_NEAR(firstRootFromBelow([](double x) { return x + 2.0; }, -3.0, 0.0, 1e-6), -2.0, 1e-12);
}

TEST(FirstRoot, ARootAtTheLowEndOrOnASampleIsFound) {
  EXPECT_EQ(firstRootFromBelow([](double x) { return x - 1.0; }, 1.0, 2.0, 1e-12), 1.0);
  // Four samples: 1.25, 1.5 (the root), ...
  EXPECT_NEAR(firstRootFromBelow([](double x) { return x - 1.5; }, 1.0, 2.0, 1e-12, 4), 1.5, 1e-11);
}

TEST(FirstRoot, IsNaNWithoutASignChangeOrWithANonFiniteSample) {
  EXPECT_TRUE(std::isnan(firstRootFromBelow([](double x) { return x * x + 1.0; }, -1.0, 1.0, 1e-9)));
  EXPECT_TRUE(std::isnan(firstRootFromBelow([](double x) { return std::log(x - 1.0); }, 0.0, 3.0, 1e-9)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(firstRootFromBelow([nan](double x) { return x < 1.2 ? 1.0 : nan; }, 0.0, 3.0, 1e-9)));
  // Two roots closer than a sample step (3/400) cancel: the sampling's resolution is the caller's.
  EXPECT_TRUE(std::isnan(firstRootFromBelow([](double x) { return (x - 1.001) * (x - 1.002); }, 0.0, 3.0, 1e-9)));
}

}  // namespace
}  // namespace atshift
