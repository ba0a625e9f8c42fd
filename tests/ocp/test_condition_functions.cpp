// The final-condition adaptors StateOnlyRows and StackedConditions (ocp/state_only_rows.hpp,
// ocp/stacked_conditions.hpp) on a small nonlinear stage function with hand-coded derivatives:
// values against the stage's rows evaluated directly, Jacobians and Hessians against central
// differences (support/finite_difference.hpp), rejected input, allocation-free callbacks, and
// the debug check that a selected row does not depend on the control.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "atshift/core/debug_check.hpp"
#include "atshift/ocp/stacked_conditions.hpp"
#include "atshift/ocp/state_only_rows.hpp"
#include "support/allocation_counter.hpp"
#include "support/finite_difference.hpp"
#include "support/thrown_message.hpp"
#include "support/toy_stages.hpp"

namespace atshift::ocp {
namespace {

using testing::NonlinearStage;  // nx = 3, nu = 2, h = [f; y] with y0 and y2 free of u

Eigen::MatrixXd randomMatrix(int rows, int cols, std::mt19937& generator) {
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) m(i, j) = uniform(generator);
  return m;
}

std::shared_ptr<const StageFunction> stage() {
  static const auto shared = std::make_shared<const NonlinearStage>();
  return shared;
}

constexpr int kStates = 4;  // this test's condition functions act on 4 states: x_s = M·x
constexpr int kPoints = 5;

// The derivatives of a function of x alone (nu = 0) against central differences: the Jacobian,
// and the Hessian of w'e as the Jacobian of the exact gradient J'w, with random weights on every
// row at once and with each row alone (w = e_r). calcHessian runs on data of its own, without an
// earlier calcDiff there: it must be self-contained.
struct DerivativeCheckers {
  testing::DifferenceChecker jacobian, weighted, single;
  explicit DerivativeCheckers(const std::string& what)
      : jacobian(what + ": de/dx"), weighted(what + ": Hessian of w'e, random w"),
        single(what + ": Hessian of each row of e") {}

  void check(const StageFunction& e, const Eigen::VectorXd& x, const std::string& label, std::mt19937& generator) {
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    const Eigen::VectorXd none, scales = Eigen::VectorXd::Ones(e.nx());
    std::unique_ptr<StageData> data = e.createData(), probe = e.createData(), hessian_data = e.createData();
    const auto values = [&](const Eigen::VectorXd& v) {
      e.calc(*probe, v, none);
      return Eigen::VectorXd(probe->values);
    };
    Eigen::VectorXd weights(e.nh());
    const auto gradient = [&](const Eigen::VectorXd& v) {
      e.calcDiff(*probe, v, none);
      return Eigen::VectorXd(probe->jacobian.transpose() * weights);
    };
    e.calcDiff(*data, x, none);
    EXPECT_EQ(data->values, values(x)) << label;  // calcDiff's values are calc's
    const Eigen::MatrixXd J = data->jacobian;
    jacobian.jacobian(label, values, x, scales, J);
    const Eigen::VectorXd row_size = (J.cwiseAbs() * scales + data->values.cwiseAbs()).cwiseMax(1e-300);
    for (int i = 0; i < e.nh(); ++i) weights[i] = uniform(generator) / row_size[i];
    e.calcHessian(*hessian_data, x, none, weights);
    const Eigen::MatrixXd& H = hessian_data->hessian;
    EXPECT_LE((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-14 * H.cwiseAbs().maxCoeff()) << label;
    weighted.jacobian(label, gradient, x, scales, H, J.cwiseAbs().transpose() * weights.cwiseAbs());
    for (int row = 0; row < e.nh(); ++row) {
      weights.setZero();
      weights[row] = 1.0;
      std::unique_ptr<StageData> fresh = e.createData();
      e.calcHessian(*fresh, x, none, weights);
      single.jacobian(label + ", row " + std::to_string(row), gradient, x, scales, fresh->hessian,
                      J.row(row).cwiseAbs().transpose());
    }
  }
  void expectNotVacuous() const {
    EXPECT_TRUE(jacobian.notVacuous());
    EXPECT_TRUE(weighted.notVacuous());
    EXPECT_TRUE(single.notVacuous());
  }
};

// The fixture's own derivatives, so that a failure below points at the adaptors.
TEST(NonlinearTestStage, DerivativesMatchCentralDifferences) {
  std::mt19937 generator(3);
  const NonlinearStage s;
  testing::DifferenceChecker jacobian("the test stage: dh/dz"), hessian("the test stage: Hessian of w'h");
  std::unique_ptr<StageData> data = s.createData(), probe = s.createData();
  Eigen::VectorXd weights(s.nh());
  const auto values = [&](const Eigen::VectorXd& z) {
    s.calc(*probe, z.head(3), z.tail(2));
    return Eigen::VectorXd(probe->values);
  };
  const auto gradient = [&](const Eigen::VectorXd& z) {
    s.calcDiff(*probe, z.head(3), z.tail(2));
    return Eigen::VectorXd(probe->jacobian.transpose() * weights);
  };
  for (int point = 0; point < kPoints; ++point) {
    const Eigen::VectorXd z = randomMatrix(5, 1, generator);
    weights = randomMatrix(6, 1, generator);
    s.calcDiff(*data, z.head(3), z.tail(2));
    jacobian.jacobian("point " + std::to_string(point), values, z, Eigen::VectorXd::Ones(5), data->jacobian);
    s.calcHessian(*data, z.head(3), z.tail(2), weights);
    hessian.jacobian("point " + std::to_string(point), gradient, z, Eigen::VectorXd::Ones(5), data->hessian);
  }
  EXPECT_TRUE(jacobian.notVacuous());
  EXPECT_TRUE(hessian.notVacuous());
}

TEST(StateOnlyRows, ValuesAreTheStagesRowsAtTheMappedStateAndControl) {
  std::mt19937 generator(5);
  const Eigen::MatrixXd M = randomMatrix(3, kStates, generator);
  const Eigen::Vector2d u0(0.7, -1.3);
  const StateOnlyRows e(stage(), {3, 5}, M, u0);
  EXPECT_EQ(e.nx(), kStates);
  EXPECT_EQ(e.nu(), 0);
  EXPECT_EQ(e.nh(), 2);
  std::unique_ptr<StageData> data = e.createData(), direct = stage()->createData();
  for (int point = 0; point < kPoints; ++point) {
    const Eigen::VectorXd x = randomMatrix(kStates, 1, generator);
    const Eigen::VectorXd xs = M * x;
    e.calc(*data, x, Eigen::VectorXd());
    // y0 = x0²·x1 + sin(x2), y2 = exp(0.3·x1)·x2 at x_s = M·x, written out.
    EXPECT_NEAR(data->values[0], xs[0] * xs[0] * xs[1] + std::sin(xs[2]), 1e-15);
    EXPECT_NEAR(data->values[1], std::exp(0.3 * xs[1]) * xs[2], 1e-15);
    stage()->calc(*direct, xs, u0);
    EXPECT_EQ(data->values[0], direct->values[3]);
    EXPECT_EQ(data->values[1], direct->values[5]);
  }
}

TEST(StateOnlyRows, JacobianAndHessianMatchCentralDifferences) {
  std::mt19937 generator(7);
  DerivativeCheckers plain("rows {3, 5}"), repeated("rows {5, 3, 5}");
  const Eigen::MatrixXd M = randomMatrix(3, kStates, generator);
  const StateOnlyRows e(stage(), {3, 5}, M, Eigen::Vector2d(0.7, -1.3));
  // A repeated row takes the sum of its weights in the Hessian.
  const StateOnlyRows f(stage(), {5, 3, 5}, randomMatrix(3, kStates, generator), Eigen::Vector2d(-0.2, 0.4));
  for (int point = 0; point < kPoints; ++point) {
    const Eigen::VectorXd x = randomMatrix(kStates, 1, generator);
    plain.check(e, x, "point " + std::to_string(point), generator);
    repeated.check(f, x, "point " + std::to_string(point), generator);
  }
  plain.expectNotVacuous();
  repeated.expectNotVacuous();
}

// Two parts on the same 4 states through different maps, rows and controls.
struct TwoParts {
  std::mt19937 generator{11};
  std::shared_ptr<const StateOnlyRows> first =
      std::make_shared<StateOnlyRows>(stage(), std::vector<int>{3, 5}, randomMatrix(3, kStates, generator),
                                      Eigen::Vector2d(0.7, -1.3));
  std::shared_ptr<const StateOnlyRows> second =
      std::make_shared<StateOnlyRows>(stage(), std::vector<int>{5, 3, 5}, randomMatrix(3, kStates, generator),
                                      Eigen::Vector2d(-0.2, 0.4));
  StackedConditions stacked{{first, second}};
};

TEST(StackedConditions, ValuesAndJacobianAreThePartsStacked) {
  TwoParts p;
  EXPECT_EQ(p.stacked.nx(), kStates);
  EXPECT_EQ(p.stacked.nu(), 0);
  EXPECT_EQ(p.stacked.nh(), 5);
  EXPECT_EQ(p.stacked.offset(1), 2);
  std::unique_ptr<StageData> data = p.stacked.createData(), a = p.first->createData(), b = p.second->createData();
  const Eigen::VectorXd none;
  for (int point = 0; point < kPoints; ++point) {
    const Eigen::VectorXd x = randomMatrix(kStates, 1, p.generator);
    p.first->calcDiff(*a, x, none);
    p.second->calcDiff(*b, x, none);
    p.stacked.calc(*data, x, none);
    EXPECT_EQ(data->values.head(2), a->values);
    EXPECT_EQ(data->values.tail(3), b->values);
    p.stacked.calcDiff(*data, x, none);
    EXPECT_EQ(data->values.head(2), a->values);
    EXPECT_EQ(data->values.tail(3), b->values);
    EXPECT_EQ(data->jacobian.topRows(2), a->jacobian);
    EXPECT_EQ(data->jacobian.bottomRows(3), b->jacobian);
  }
}

TEST(StackedConditions, JacobianAndHessianMatchCentralDifferences) {
  TwoParts p;
  DerivativeCheckers checkers("two stacked StateOnlyRows");
  for (int point = 0; point < kPoints; ++point)
    checkers.check(p.stacked, randomMatrix(kStates, 1, p.generator), "point " + std::to_string(point), p.generator);
  checkers.expectNotVacuous();
}

TEST(StateOnlyRows, RejectsBadInput) {
  const Eigen::MatrixXd M = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::Vector2d u0(0.5, 0.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NO_THROW(StateOnlyRows(stage(), {3, 3, 5}, M, u0));  // repeats are allowed
  EXPECT_THROW(StateOnlyRows(nullptr, {3}, M, u0), std::invalid_argument);
  EXPECT_THROW(StateOnlyRows(stage(), {3, 6}, M, u0), std::invalid_argument);
  EXPECT_THROW(StateOnlyRows(stage(), {-1}, M, u0), std::invalid_argument);
  EXPECT_THROW(StateOnlyRows(stage(), {3}, Eigen::MatrixXd::Identity(4, 4), u0), std::invalid_argument);
  EXPECT_THROW(StateOnlyRows(stage(), {3}, M, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_THROW(StateOnlyRows(stage(), {3}, M, Eigen::VectorXd()), std::invalid_argument);
  Eigen::MatrixXd bad_map = M;
  bad_map(1, 2) = nan;
  EXPECT_THROW(StateOnlyRows(stage(), {3}, bad_map, u0), std::invalid_argument);
  bad_map(1, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(StateOnlyRows(stage(), {3}, bad_map, u0), std::invalid_argument);
  EXPECT_THROW(StateOnlyRows(stage(), {3}, M, Eigen::Vector2d(0.0, nan)), std::invalid_argument);

  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StateOnlyRows(nullptr, {3}, M, u0); }),
            "StateOnlyRows: no stage function given");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StateOnlyRows(stage(), {3, 6}, M, u0); }),
            "StateOnlyRows: row 6 out of range (the stage has 6 values)");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StateOnlyRows(stage(), {3}, Eigen::MatrixXd::Identity(4, 4), u0); }),
            "StateOnlyRows: the input map has 4 rows, expected one per stage state (3)");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StateOnlyRows(stage(), {3}, M, Eigen::VectorXd::Zero(3)); }),
            "StateOnlyRows: the control has 3 entries, expected one per stage control (2)");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StateOnlyRows(stage(), {3}, bad_map, u0); }),
            "StateOnlyRows: the input map has a non-finite entry");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StateOnlyRows(stage(), {3}, M, Eigen::Vector2d(0.0, nan)); }),
            "StateOnlyRows: the control has a non-finite entry");
}

TEST(StackedConditions, RejectsBadInput) {
  using Parts = std::vector<std::shared_ptr<const StageFunction>>;
  const auto on = [](int n) {
    return std::make_shared<const StateOnlyRows>(stage(), std::vector<int>{3}, Eigen::MatrixXd::Ones(3, n),
                                                 Eigen::Vector2d(0.0, 0.0));
  };
  EXPECT_NO_THROW(StackedConditions(Parts{on(4), on(4)}));
  EXPECT_THROW(StackedConditions(Parts{}), std::invalid_argument);
  EXPECT_THROW(StackedConditions(Parts{on(4), nullptr}), std::invalid_argument);
  EXPECT_THROW(StackedConditions(Parts{on(3), stage()}), std::invalid_argument);  // nx 3 too, but 2 controls
  EXPECT_THROW(StackedConditions(Parts{on(4), on(3)}), std::invalid_argument);

  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StackedConditions(Parts{}); }), "StackedConditions: no conditions given");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StackedConditions(Parts{on(4), nullptr}); }),
            "StackedConditions: part 1 is null");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StackedConditions(Parts{on(3), stage()}); }),
            "StackedConditions: part 1 has 2 controls, expected a function of the state alone (nu = 0)");
  EXPECT_EQ(testing::messageOf<std::invalid_argument>([&] { StackedConditions(Parts{on(4), on(3)}); }),
            "StackedConditions: part 1 has 3 states, part 0 has 4");
}

TEST(ConditionFunctions, CallbacksAllocateNothing) {
  ASSERT_TRUE(testing::allocationCounterWorks());
  TwoParts p;
  std::unique_ptr<StageData> rows_data = p.second->createData(), stacked_data = p.stacked.createData();
  const Eigen::VectorXd none;
  Eigen::VectorXd x = randomMatrix(kStates, 1, p.generator);
  const Eigen::VectorXd rows_weights = randomMatrix(3, 1, p.generator), stacked_weights = randomMatrix(5, 1, p.generator);
  const auto evaluate = [&] {
    p.second->calc(*rows_data, x, none);
    p.second->calcDiff(*rows_data, x, none);
    p.second->calcHessian(*rows_data, x, none, rows_weights);
    p.stacked.calc(*stacked_data, x, none);
    p.stacked.calcDiff(*stacked_data, x, none);
    p.stacked.calcHessian(*stacked_data, x, none, stacked_weights);
  };
  evaluate();  // first evaluation: every buffer exists afterwards
  const long before = testing::heapAllocations();
  for (int k = 0; k < 3; ++k) {
    x.array() += 1e-2;
    evaluate();
  }
  EXPECT_EQ(testing::heapAllocations() - before, 0) << "callbacks allocated";
  EXPECT_TRUE(std::isfinite(rows_data->hessian.sum() + stacked_data->hessian.sum() + stacked_data->jacobian.sum()));
}

// The debug checks (core/debug_check.hpp): skipped in a build without ATSHIFT_DEBUG_CHECKS.
TEST(ConditionFunctionsDebugChecks, ARowThatDependsOnTheControlAborts) {
  if (!debugChecksEnabled()) GTEST_SKIP() << "built without ATSHIFT_DEBUG_CHECKS";
  // y1 = x0·u0: dy1/du0 = x0 ≠ 0 at x_s = x. The same evaluation with the u-free rows passes.
  const StateOnlyRows bad(stage(), {3, 4}, Eigen::MatrixXd::Identity(3, 3), Eigen::Vector2d(0.5, 0.5));
  const StateOnlyRows good(stage(), {3, 5}, Eigen::MatrixXd::Identity(3, 3), Eigen::Vector2d(0.5, 0.5));
  const Eigen::Vector3d x(0.8, -0.4, 0.3);
  std::unique_ptr<StageData> bad_data = bad.createData(), good_data = good.createData();
  good.calcDiff(*good_data, x, Eigen::VectorXd());
  EXPECT_DEATH(bad.calcDiff(*bad_data, x, Eigen::VectorXd()), "a selected row depends on the control");
}

TEST(ConditionFunctionsDebugChecks, TheAdaptorsRefuseAnotherFunctionsData) {
  if (!debugChecksEnabled()) GTEST_SKIP() << "built without ATSHIFT_DEBUG_CHECKS";
  TwoParts p;
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(kStates), none;
  std::unique_ptr<StageData> first_data = p.first->createData(), stacked_data = p.stacked.createData();
  EXPECT_DEATH(p.second->calc(*first_data, x, none), "StageData made by another StageFunction");
  const StackedConditions other{{p.first, p.second}};
  EXPECT_DEATH(other.calc(*stacked_data, x, none), "StageData made by another StageFunction");
}

}  // namespace
}  // namespace atshift::ocp
