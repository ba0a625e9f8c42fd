// CubicSpline: exact reproduction where a natural spline must be exact, C2 continuity at
// knots, derivatives against finite differences, range handling and table validation.

#include "atshift/numerics/cubic_spline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "support/finite_difference.hpp"

namespace atshift {
namespace {

// The natural spline is the unique C2 piecewise cubic with knots at the data and zero
// curvature at both ends. So it must reproduce exactly (a) any straight line and (b) any
// function that already is such a spline. (b): with knots 0, 1, 2 and s'' = x on [0, 1],
// 2 − x on [1, 2] (zero at both ends, continuous at 1), integrating twice and matching value
// and slope at 1 gives
//     f(x) = x³/6                      on [0, 1]
//     f(x) = (2 − x)³/6 + x − 1        on [1, 2]   (f(1) = 1/6, f'(1) = 1/2 on both sides).
// We scale and shift it to non-unit knots and add a line, so nothing is accidentally trivial.
struct ReferenceSpline {
  double x0 = -0.7, scale = 1.3, amplitude = 2.5, a = 0.4, b = -1.1;
  double u(double x) const { return (x - x0) / scale; }
  double base(double t) const {
    return t <= 1.0 ? t * t * t / 6.0 : std::pow(2.0 - t, 3) / 6.0 + t - 1.0;
  }
  double baseD1(double t) const { return t <= 1.0 ? t * t / 2.0 : 1.0 - std::pow(2.0 - t, 2) / 2.0; }
  double baseD2(double t) const { return t <= 1.0 ? t : 2.0 - t; }
  double f(double x) const { return amplitude * base(u(x)) + a + b * x; }
  double d1(double x) const { return amplitude * baseD1(u(x)) / scale + b; }
  double d2(double x) const { return amplitude * baseD2(u(x)) / (scale * scale); }
  double knot(int i) const { return x0 + scale * i; }
};

TEST(CubicSpline, ReproducesANaturalCubicSplineExactly) {
  const ReferenceSpline ref;
  const CubicSpline spline({ref.knot(0), ref.knot(1), ref.knot(2)},
                           {ref.f(ref.knot(0)), ref.f(ref.knot(1)), ref.f(ref.knot(2))});
  for (int k = 0; k <= 200; ++k) {
    const double x = ref.knot(0) + (ref.knot(2) - ref.knot(0)) * k / 200.0;
    const Derivatives1D s = spline.evaluate(x);
    EXPECT_NEAR(s.value, ref.f(x), 1e-13) << "x = " << x;
    EXPECT_NEAR(s.first, ref.d1(x), 1e-12) << "x = " << x;
    EXPECT_NEAR(s.second, ref.d2(x), 1e-12) << "x = " << x;
  }
}

TEST(CubicSpline, ReproducesStraightLinesOnUnevenKnots) {
  const std::vector<double> x{-3.0, -2.9, -1.0, 0.5, 0.51, 4.0, 10.0};
  std::vector<double> y;
  for (double xi : x) y.push_back(2.0 - 0.75 * xi);
  const CubicSpline spline(x, y);
  for (double q = -3.0; q <= 10.0; q += 0.0137) {
    const Derivatives1D s = spline.evaluate(q);
    EXPECT_NEAR(s.value, 2.0 - 0.75 * q, 1e-12);
    EXPECT_NEAR(s.first, -0.75, 1e-12);
    EXPECT_NEAR(s.second, 0.0, 1e-12);
  }
}

TEST(CubicSpline, TwoPointsGiveTheStraightLine) {
  const CubicSpline spline({1.0, 3.0}, {5.0, 1.0});
  const Derivatives1D s = spline.evaluate(2.5);
  EXPECT_DOUBLE_EQ(s.value, 2.0);
  EXPECT_DOUBLE_EQ(s.first, -2.0);
  EXPECT_DOUBLE_EQ(s.second, 0.0);
}

TEST(CubicSpline, InterpolatesTheDataAndHasNaturalEnds) {
  const std::vector<double> x{0.0, 0.3, 0.7, 1.5, 2.0, 3.1};
  const std::vector<double> y{1.0, -0.5, 2.0, 2.2, 0.0, 4.0};
  const CubicSpline spline(x, y);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(spline.evaluate(x[i]).value, y[i], 1e-13);
  EXPECT_NEAR(spline.evaluate(x.front()).second, 0.0, 1e-12);
  EXPECT_NEAR(spline.evaluate(x.back()).second, 0.0, 1e-12);
}

TEST(CubicSpline, IsTwiceContinuouslyDifferentiableAtEveryKnot) {
  const std::vector<double> x{0.0, 0.3, 0.7, 1.5, 2.0, 3.1};
  const std::vector<double> y{1.0, -0.5, 2.0, 2.2, 0.0, 4.0};
  const CubicSpline spline(x, y);
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    const double left = std::nextafter(x[i], -1e9), right = std::nextafter(x[i], 1e9);
    const Derivatives1D l = spline.evaluate(left), r = spline.evaluate(right);
    EXPECT_NEAR(l.value, r.value, 1e-12) << "knot " << i;
    EXPECT_NEAR(l.first, r.first, 1e-11) << "knot " << i;
    EXPECT_NEAR(l.second, r.second, 1e-10) << "knot " << i;
  }
}

TEST(CubicSpline, ConvergesToASmoothFunctionAtFourthOrderInTheInterior) {
  // A natural spline of sin on [0, pi] (sin'' = 0 at both ends, so the end condition is
  // consistent): halving h must cut the interior error by about 16.
  const auto maxError = [](int n) {
    std::vector<double> x, y;
    for (int i = 0; i <= n; ++i) {
      x.push_back(M_PI * i / n);
      y.push_back(std::sin(x.back()));
    }
    const CubicSpline spline(x, y);
    double worst = 0.0;
    for (double q = 0.5; q <= 2.6; q += 0.001) worst = std::max(worst, std::abs(spline.value(q) - std::sin(q)));
    return worst;
  };
  const double coarse = maxError(16), fine = maxError(32);
  EXPECT_LT(coarse, 1e-5);
  EXPECT_GT(coarse / fine, 12.0);
}

TEST(CubicSpline, DerivativesMatchCentralDifferences) {
  const std::vector<double> x{500, 600, 800, 1000, 1200, 1400, 1600, 1800, 2000, 2100, 2200};
  const std::vector<double> y{1000, 1400, 2000, 2525, 2525, 2500, 2300, 1950, 1600, 1250, 600};
  const CubicSpline spline(x, y);
  testing::DifferenceChecker checker("spline derivatives");
  for (double q = 505.0; q < 2200.0; q += 37.3) {
    const Derivatives1D s = spline.evaluate(q);
    const std::string at = "q = " + std::to_string(q);
    checker.derivative(at + ", first", [&](double v) { return spline.value(v); }, q, q, s.first);
    checker.derivative(at + ", second", [&](double v) { return spline.evaluate(v).first; }, q, q, s.second);
  }
  // Across each interior knot (the third derivative jumps there): steps straddle it.
  for (std::size_t i = 1; i + 1 < x.size(); ++i)
    for (double offset : {-0.01, 0.0, 0.013}) {
      const double q = x[i] + offset;
      const Derivatives1D s = spline.evaluate(q);
      const std::string at = "knot " + std::to_string(i) + " + " + std::to_string(offset);
      checker.derivative(at + ", first", [&](double v) { return spline.value(v); }, q, q, s.first);
      checker.derivative(at + ", second", [&](double v) { return spline.evaluate(v).first; }, q, q, s.second);
    }
  EXPECT_TRUE(checker.notVacuous());
}

TEST(CubicSpline, CheckedQueriesOutsideTheTableThrowNamingTheTable) {
  const CubicSpline spline({0.0, 0.5, 1.3}, {900.0, 900.0, -972.0}, "torque_converter.mp1000");
  EXPECT_TRUE(spline.inRange(0.0));
  EXPECT_TRUE(spline.inRange(1.3));
  EXPECT_FALSE(spline.inRange(1.31));
  EXPECT_FALSE(spline.inRange(-1e-9));
  EXPECT_FALSE(spline.inRange(std::nan("")));
  try {
    spline.evaluate(1.4);
    FAIL() << "expected std::domain_error";
  } catch (const std::domain_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("torque_converter.mp1000"), std::string::npos) << what;
    EXPECT_NE(what.find("1.4"), std::string::npos) << what;
    EXPECT_NE(what.find("[0, 1.3]"), std::string::npos) << what;
  }
  EXPECT_THROW(spline.evaluate(std::nan("")), std::domain_error);
}

TEST(CubicSpline, UncheckedQueriesExtendTheEndCubics) {
  const std::vector<double> x{0.0, 1.0, 2.5, 3.0};
  const std::vector<double> y{0.0, 2.0, 1.0, 1.5};
  const CubicSpline spline(x, y);
  // Beyond each end the spline continues the end interval's cubic: a Taylor expansion from
  // the end knot with the end's value, slope, curvature (0, natural) and third derivative.
  const auto thirdDerivative = [&](double at) {
    const double h = 1e-3;
    return (spline.evaluate(at + h).second - spline.evaluate(at - h).second) / (2.0 * h);
  };
  const double d3_last = thirdDerivative(2.9), d3_first = thirdDerivative(0.1);
  const Derivatives1D end = spline.evaluate(3.0), start = spline.evaluate(0.0);
  for (double dx : {0.01, 0.2, 1.0}) {
    EXPECT_NEAR(spline.evaluateUnchecked(3.0 + dx).value,
                end.value + end.first * dx + d3_last * dx * dx * dx / 6.0, 1e-8);
    EXPECT_NEAR(spline.evaluateUnchecked(-dx).value,
                start.value - start.first * dx - d3_first * dx * dx * dx / 6.0, 1e-8);
  }
  EXPECT_NO_THROW(spline.evaluate(5.0, TableBounds::Extend));
}

TEST(CubicSpline, ConstructionRejectsBrokenTables) {
  EXPECT_THROW(CubicSpline({0.0, 1.0}, {0.0}), std::invalid_argument);
  EXPECT_THROW(CubicSpline({0.0}, {0.0}), std::invalid_argument);
  EXPECT_THROW(CubicSpline({}, {}), std::invalid_argument);
  EXPECT_THROW(CubicSpline({0.0, 1.0, 1.0}, {0.0, 1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(CubicSpline({0.0, 2.0, 1.0}, {0.0, 1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(CubicSpline({0.0, std::nan(""), 1.0}, {0.0, 1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(CubicSpline({0.0, 1.0}, {0.0, INFINITY}), std::invalid_argument);
  try {
    CubicSpline({0.0, 0.5, 0.5}, {0.0, 1.0, 2.0}, "mp1000");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "mp1000: abscissae must be strictly increasing, but entry 2 (0.5) is not "
                 "greater than entry 1 (0.5)");
  }
  int bad = 0;
  bool in_y = false;
  EXPECT_EQ(CubicSpline::checkTable({0.0, 1.0}, {0.0, NAN}, &bad, &in_y),
            "value 1 is not a finite number");
  EXPECT_EQ(bad, 1);
  EXPECT_TRUE(in_y);
  EXPECT_EQ(CubicSpline::checkTable({0.0, 1.0}, {0.0, 1.0}), "");
}

}  // namespace
}  // namespace atshift
