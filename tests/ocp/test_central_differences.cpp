// The finite-difference rule every derivative test and checkStageFunction use
// (lib/atshift/ocp/central_differences.hpp), against closed forms: for a cubic the central
// differences are exact polynomials in the step (((x+h)³ − (x−h)³)/2h = 3x² + h²), so the two
// differences, their estimate and every verdict are known in advance.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "atshift/ocp/central_differences.hpp"

namespace atshift::ocp {
namespace {

const double kEps = std::numeric_limits<double>::epsilon();

// f(x) = [x³, 5]: a cubic and a constant, at x = 2 with scale 1 (h = 1e-4).
Eigen::VectorXd cubicAndConstant(const Eigen::VectorXd& x) { return Eigen::Vector2d(x[0] * x[0] * x[0], 5.0); }

class CubicDifferences : public ::testing::Test {
 protected:
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 2.0), scale = Eigen::VectorXd::Constant(1, 1.0);
  const DifferenceCheckOptions options{};
  const double h = options.relative_step;
  const DifferenceTable table = centralDifferences(cubicAndConstant, x, scale, options);
};

TEST_F(CubicDifferences, AreThePolynomialsOfTheStep) {
  // Round-off of the differences: about eps·8/h = 2e-11.
  EXPECT_NEAR(table.coarse(0, 0), 12.0 + h * h, 1e-10);
  EXPECT_NEAR(table.fine(0, 0), 12.0 + h * h / 4.0, 1e-10);
  EXPECT_EQ(table.fine(1, 0), 0.0);
  // M_0 = max |x³| over the evaluations + |D1|·s; M_1 = 5.
  EXPECT_NEAR(table.magnitude[0], std::pow(2.0 + h, 3) + 12.0 + h * h, 1e-9);
  EXPECT_DOUBLE_EQ(table.magnitude[1], 5.0);
  // The estimate is |D1 − D2| = ¾h² plus the round-off floor 10·eps·M/h.
  const double floor0 = options.roundoff_factor * kEps * table.magnitude[0] / h;
  EXPECT_NEAR(table.estimate(0, 0), 0.75 * h * h + floor0, 1e-10);
  EXPECT_DOUBLE_EQ(table.estimate(1, 0), options.roundoff_factor * kEps * 5.0 / h);
}

TEST_F(CubicDifferences, JudgeEachEntryByItsOwnEstimate) {
  const EntryJudgement exact = judgeEntry(table, 0, 0, 12.0, 1.0, options);
  EXPECT_TRUE(exact.passed);
  EXPECT_EQ(exact.resolution, EntryResolution::Checked);
  EXPECT_DOUBLE_EQ(exact.bound, options.estimate_factor * table.estimate(0, 0) + options.relative_tolerance * 12.0);
  // 1e-6 off: above the bound of about 1.5e-7 (4·¾h² + 1e-8·12).
  EXPECT_FALSE(judgeEntry(table, 0, 0, 12.0 + 1e-6, 1.0, options).passed);
  EXPECT_FALSE(judgeEntry(table, 0, 0, std::nan(""), 1.0, options).passed);
  // The constant row: an exact zero, a rounding-level entry compared like one, and a small
  // entry that its round-off floor (1e-10) still resolves, so that it fails.
  EXPECT_EQ(judgeEntry(table, 1, 0, 0.0, 1.0, options).resolution, EntryResolution::Zero);
  EXPECT_TRUE(judgeEntry(table, 1, 0, 0.0, 1.0, options).passed);
  const EntryJudgement rounding = judgeEntry(table, 1, 0, 1e-14, 1.0, options);
  EXPECT_EQ(rounding.resolution, EntryResolution::Negligible);
  EXPECT_TRUE(rounding.passed);
  const EntryJudgement small = judgeEntry(table, 1, 0, 1e-7, 1.0, options);
  EXPECT_EQ(small.resolution, EntryResolution::Checked);
  EXPECT_FALSE(small.passed);
  // An entry the estimate (¾h² = 7.5e-9, times 4) cannot tell from zero is unchecked.
  EXPECT_EQ(judgeEntry(table, 0, 0, 1e-8, 1.0, options).resolution, EntryResolution::Unchecked);
}

TEST_F(CubicDifferences, TakeTheCallersTermSizesIntoTheRoundOffFloor) {
  const DifferenceTable wider = centralDifferences(cubicAndConstant, x, scale, options, Eigen::Vector2d(0.0, 1e6));
  EXPECT_DOUBLE_EQ(wider.magnitude[1], 5.0 + 1e6);
  EXPECT_DOUBLE_EQ(wider.estimate(1, 0), options.roundoff_factor * kEps * (5.0 + 1e6) / h);
  EXPECT_DOUBLE_EQ(wider.estimate(0, 0), table.estimate(0, 0));
}

TEST(CentralDifferences, StepsAreRelativeToEachVariablesScale) {
  // f = x0·x1² with scales 1 and 1e3: the steps are 1e-4 and 0.1 (f is linear in x0 and
  // quadratic in x1, so both differences are exact up to round-off).
  const auto f = [](const Eigen::VectorXd& v) { return Eigen::VectorXd::Constant(1, v[0] * v[1] * v[1]); };
  const DifferenceTable t = centralDifferences(f, Eigen::Vector2d(3.0, 200.0), Eigen::Vector2d(1.0, 1e3));
  EXPECT_NEAR(t.fine(0, 1), 2.0 * 3.0 * 200.0, 1e-6);
  EXPECT_NEAR(t.coarse(0, 0), 200.0 * 200.0, 1e-5);
  // The round-off floors differ by the ratio of the steps.
  const double floor0 = t.estimate(0, 0) - std::abs(t.coarse(0, 0) - t.fine(0, 0));
  const double floor1 = t.estimate(0, 1) - std::abs(t.coarse(0, 1) - t.fine(0, 1));
  EXPECT_NEAR(floor0 / floor1, 1e3, 1e-6);
}

TEST(CentralDifferences, RefuseScalesThatAreNotPositiveAndFunctionsThatChangeSize) {
  EXPECT_THROW(centralDifferences(cubicAndConstant, Eigen::VectorXd::Constant(1, 2.0), Eigen::VectorXd::Constant(1, 0.0)),
               std::invalid_argument);
  EXPECT_THROW(centralDifferences(cubicAndConstant, Eigen::VectorXd::Constant(1, 2.0), Eigen::VectorXd()),
               std::invalid_argument);
  const auto growing = [](const Eigen::VectorXd& v) { return Eigen::VectorXd::Constant(v[0] > 2.0 ? 2 : 1, 1.0); };
  EXPECT_THROW(centralDifferences(growing, Eigen::VectorXd::Constant(1, 2.0), Eigen::VectorXd::Constant(1, 1.0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace atshift::ocp
