// checkStageFunction (lib/atshift/ocp/stage_function_check.hpp), the finite-difference check a
// user runs on a model of their own: it passes on every toy stage of the OCP tests and on the
// real shift dynamics at one point, and it fails on a seeded wrong Jacobian entry, a seeded wrong
// Hessian entry and calcDiff values that are not calc's, naming the entry; a check that cannot
// resolve the derivatives fails rather than passing; bad sizes and scales are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "atshift/ocp/stage_function_check.hpp"
// First: optimization/model_stage_function.hpp uses TableBounds without including its header.
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "atshift/optimization/shift_stage_function.hpp"
#include "powertrain/powertrain_dynamics_cases.hpp"
#include "support/reference_powertrain.hpp"
#include "support/thrown_message.hpp"
#include "support/toy_stages.hpp"

namespace atshift::ocp {
namespace {

using testing::NonlinearStage;

// A point with no zero coordinate, so that no toy's derivative vanishes there by accident.
Eigen::VectorXd pointOfSize(int n, double offset) {
  Eigen::VectorXd z(n);
  for (int j = 0; j < n; ++j) z[j] = offset + 0.37 * (j + 1) * (j % 2 == 0 ? 1.0 : -1.0);
  return z;
}

StageFunctionCheck checkAtAPoint(const StageFunction& stage) {
  return checkStageFunction(stage, pointOfSize(stage.nx(), 0.4), pointOfSize(stage.nu(), -0.6));
}

TEST(StageFunctionCheck, PassesOnEveryToyStageComparingEveryEntry) {
  Eigen::MatrixXd F(2, 2), G(2, 1), C(1, 2), D(1, 1);
  F << 0.0, 1.0, -2.0, -0.3;
  G << 0.0, 1.0;
  C << 1.0, 0.5;
  D << 2.0;
  std::vector<std::pair<std::string, std::shared_ptr<const StageFunction>>> stages = {
      {"DoubleIntegrator", std::make_shared<testing::DoubleIntegrator>(0.3)},
      {"EndConditions", std::make_shared<testing::EndConditions>()},
      {"LinearStage", std::make_shared<testing::LinearStage>(F, G, Eigen::Vector2d(0.1, 0.2), C, D)},
      {"Cart", std::make_shared<testing::Cart>(0.3)},
      {"ThreeState", std::make_shared<testing::ThreeState>()},
      {"Cubic", std::make_shared<testing::Cubic>()},
      {"NonlinearStage", std::make_shared<NonlinearStage>()},
      {"Oscillator", std::make_shared<testing::Oscillator>(2.0)},
  };
  for (const auto& [name, stage] : stages) {
    const StageFunctionCheck check = checkAtAPoint(*stage);
    EXPECT_TRUE(check.passed()) << name << ": " << check.report();
    const int nh = stage->nh(), nz = stage->nx() + stage->nu();
    EXPECT_EQ(check.compared, nh + nh * nz + nh * nz * nz) << name << ": values, Jacobian and every output's Hessian";
    EXPECT_TRUE(check.worst.empty()) << name;
  }
}

// NonlinearStage with one derivative wrong, as a user's model might have it.
class SeededError : public NonlinearStage {
 public:
  enum class Where { Jacobian, Hessian, CalcDiffValues };
  explicit SeededError(Where where) : where_(where) {}
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    NonlinearStage::calcDiff(d, x, u);
    if (where_ == Where::Jacobian) d.jacobian(1, 4) += 1e-4;  // ∂f1/∂u1 = sin(x0) ≈ 0.7, off by 1e-4
    if (where_ == Where::CalcDiffValues) d.values[5] += 1e-9;       // y2 of calcDiff is not calc's
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    NonlinearStage::calcHessian(d, x, u, w);
    if (where_ == Where::Hessian) d.hessian(1, 3) = d.hessian(3, 1) = 0.5 * d.hessian(1, 3);  // f2's x1·u0², halved
  }

 private:
  Where where_;
};

TEST(StageFunctionCheck, NamesASeededWrongJacobianEntry) {
  const StageFunctionCheck check = checkAtAPoint(SeededError(SeededError::Where::Jacobian));
  EXPECT_FALSE(check.passed());
  ASSERT_EQ(check.failed, 1) << check.report();
  EXPECT_EQ(check.worst.front().name(3), "df[1]/du[1]");
  EXPECT_NE(check.report().find("df[1]/du[1]: analytic"), std::string::npos) << check.report();
}

TEST(StageFunctionCheck, NamesASeededWrongHessianEntryWorstFirst) {
  const StageFunctionCheck check = checkAtAPoint(SeededError(SeededError::Where::Hessian));
  EXPECT_FALSE(check.passed());
  // ∂²f2/∂x1∂u0 and its mirror: the only output whose Hessian has the entry.
  ASSERT_EQ(check.failed, 2) << check.report();
  ASSERT_EQ(check.worst.size(), 2u);
  for (const StageFunctionEntry& entry : check.worst) {
    EXPECT_EQ(entry.kind, StageFunctionEntry::Kind::Hessian);
    EXPECT_EQ(entry.output, 2);
    EXPECT_TRUE(entry.name(3) == "d2f[2]/dx[1]du[0]" || entry.name(3) == "d2f[2]/du[0]dx[1]") << entry.name(3);
    EXPECT_NEAR(entry.analytic, 0.5 * entry.finite_difference, 1e-6 * std::abs(entry.finite_difference));
  }
}

TEST(StageFunctionCheck, FindsCalcDiffValuesThatAreNotCalcs) {
  const StageFunctionCheck check = checkAtAPoint(SeededError(SeededError::Where::CalcDiffValues));
  ASSERT_EQ(check.failed, 1) << check.report();
  EXPECT_EQ(check.worst.front().name(3), "y[2] of calcDiff");
}

// NonlinearStage with every entry of f0's Jacobian row off, each by a different amount.
class GrowingErrors : public NonlinearStage {
 public:
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    NonlinearStage::calcDiff(d, x, u);
    for (int j = 0; j < 5; ++j) d.jacobian(0, j) += 1e-3 * (j + 1);
  }
};

TEST(StageFunctionCheck, KeepsTheWorstEntriesFirstAndAtMostAsManyAsAsked) {
  StageFunctionCheckOptions options;
  options.hessians = false;
  options.reported_entries = 3;
  const StageFunctionCheck check = checkStageFunction(GrowingErrors(), pointOfSize(3, 0.4), pointOfSize(2, -0.6), options);
  EXPECT_EQ(check.failed, 5);
  ASSERT_EQ(check.worst.size(), 3u);
  for (std::size_t k = 1; k < check.worst.size(); ++k)
    EXPECT_GE(std::abs(check.worst[k - 1].analytic - check.worst[k - 1].finite_difference) / check.worst[k - 1].bound,
              std::abs(check.worst[k].analytic - check.worst[k].finite_difference) / check.worst[k].bound);
  EXPECT_EQ(check.compared, 6 + 6 * 5) << "values and Jacobian only";
}

// h = sin(k·x), k = 1e4: at x = 1.3 the step 1e-4·|x| is more than a radian of the argument, so
// central differences cannot resolve its derivatives (which are exact).
class FastSine : public StageFunction {
 public:
  int nx() const override { return 1; }
  int nu() const override { return 0; }
  int nh() const override { return 1; }
  void calc(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&) const override {
    d.values[0] = std::sin(kFrequency * x[0]);
  }
  void calcDiff(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u) const override {
    calc(d, x, u);
    d.jacobian(0, 0) = kFrequency * std::cos(kFrequency * x[0]);
  }
  void calcHessian(StageData& d, const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>&,
                   const Eigen::Ref<const Eigen::VectorXd>& w) const override {
    d.hessian(0, 0) = -w[0] * kFrequency * kFrequency * std::sin(kFrequency * x[0]);
  }
  static constexpr double kFrequency = 1e4;
};

TEST(StageFunctionCheck, FailsWhenTheDifferencesCannotResolveTheDerivatives) {
  // The exact derivative passes within the enormous bound, and the check says that it checked nothing.
  const StageFunctionCheck check = checkStageFunction(FastSine(), Eigen::VectorXd::Constant(1, 1.3), Eigen::VectorXd());
  EXPECT_EQ(check.checked, 0) << check.report();
  EXPECT_FALSE(check.passed());
  EXPECT_NE(check.report().find("nothing checked"), std::string::npos) << check.report();
  ASSERT_FALSE(check.unresolved.empty());
  EXPECT_EQ(check.unresolved.front().name(1), "df[0]/dx[0]");
}

TEST(StageFunctionCheck, RefusesPointsAndScalesOfTheWrongSize) {
  const NonlinearStage stage;
  EXPECT_THROW(checkStageFunction(stage, pointOfSize(2, 0.4), pointOfSize(2, 0.1)), std::invalid_argument);
  StageFunctionCheckOptions options;
  options.x_scales = Eigen::Vector3d(1.0, 0.0, 1.0);
  EXPECT_NE(testing::messageOf<std::invalid_argument>(
                [&] { checkStageFunction(stage, pointOfSize(3, 0.4), pointOfSize(2, 0.1), options); })
                .find("x_scales[1] is not a positive number"),
            std::string::npos);
  options.x_scales = Eigen::Vector2d(1.0, 1.0);
  EXPECT_THROW(checkStageFunction(stage, pointOfSize(3, 0.4), pointOfSize(2, 0.1), options), std::invalid_argument);
}

// The real model: the shift dynamics of the reference powertrain's 1-2 (inertia phase: one
// off-going and one on-coming element slipping) as the optimiser sees them, at one point
// inside every table, with the typical magnitudes of the dynamics tests.
class StageFunctionCheckOnTheShift : public testing::ReferencePowertrainTest {};

TEST_F(StageFunctionCheckOnTheShift, PassesOnThePowertrainsStageFunction) {
  const auto dynamics = std::make_shared<const PowertrainDynamics>(PowertrainDynamics::inShift(*powertrain, shift("1", "2")));
  const ShiftStageFunction stage(dynamics);
  Eigen::VectorXd x(stage.nx()), u(stage.nu());
  x.setConstant(40.0);
  x[0] = 160.0;                                // w_e
  x[1] = 0.7 * x[0];                           // the turbine: phi = 0.7
  x[dynamics->state().torsion()] = 0.012;
  x[dynamics->state().wheelSpeed()] = 3.1;
  u.setConstant(-700.0);
  u[0] = 180.0;                                // fuel
  const Eigen::VectorXd scales = testing::PowertrainDynamicsCases::typicalScales(*dynamics);
  StageFunctionCheckOptions options;
  options.x_scales = scales.head(stage.nx());
  options.u_scales = scales.tail(stage.nu());
  const StageFunctionCheck check = checkStageFunction(stage, x, u, options);
  EXPECT_TRUE(check.passed()) << check.report();
  EXPECT_GT(check.checked, 150) << check.report();  // 185 of 2409 entries are nonzero
}

}  // namespace
}  // namespace atshift::ocp
