// The quasi-steady end of a pedal shift (quasi_steady_end.hpp): its conditions vanish exactly at
// the target gear's quasi-steady points found by the independent bisection of
// quasi_steady_point.cpp, at any end speed, and not at other states; its Jacobian and Hessian
// match finite differences on both branches of the end fuel.
#include <gtest/gtest.h>

#include <random>

#include "atshift/optimization/shift_problem.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "support/finite_difference.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

class QuasiSteadyEndTest : public testing::ReferencePowertrainTest {
 protected:
  struct Case {
    std::string from, to;
    double speed_kmh, pedal;
  };
  // Power-on and power-off, up and down; the demand below and above the full-load curve.
  const std::vector<Case> cases{{"2", "1", 6.0, 1.0}, {"1", "2", 6.0, 0.5}, {"4", "5", 15.0, 0.0}, {"5", "4", 15.0, 0.3}, {"5", "4", 15.0, 0.0}};

  std::shared_ptr<const ocp::StageFunction> endOf(const ShiftProblem& problem) const {
    return problem.ocp(ShiftObjective::MinTime).final_conditions;
  }
  Eigen::VectorXd stateOf(const ShiftProblem& problem, const OperatingPoint& op) const {
    return problem.model().stateFromBodySpeeds(op.engine_speed, op.body_speeds, op.torsion, op.wheel_speed);
  }
};

TEST_F(QuasiSteadyEndTest, ConditionsVanishAtTheTargetGearsQuasiSteadyPointsAndOnlyThere) {
  const Eigen::VectorXd none(0);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.from + "-" + c.to + " pedal " + std::to_string(c.pedal));
    const ShiftProblem problem(*powertrain, shift(c.from, c.to), c.speed_kmh, 0.0, c.pedal);
    const auto end = endOf(problem);
    ASSERT_TRUE(end);
    const bool free_engine = problem.engineEnd() == EngineEnd::Free;
    EXPECT_EQ(free_engine, (problem.type() == ShiftType::PowerOffUpshift || problem.type() == ShiftType::PowerOffDownshift)) << "the engine is free in a power-off shift only";
    EXPECT_EQ(end->nh(), problem.model().nx() - (free_engine ? 2 : 1))
        << "one degree of freedom left: the end speed; and the engine speed with a free engine";
    auto data = end->createData();
    int tested = 0;
    for (double factor : {1.0, 0.9, 1.1, 1.25}) {
      const OperatingPoint op = quasiSteadyOperatingPoint(*powertrain, problem.shift().to, factor * c.speed_kmh,
                                                          problem.demandedFuel());
      if (op.full_load != (problem.endFuelBranch() == EndFuel::FullLoad)) continue;  // the other branch
      const Eigen::VectorXd x = stateOf(problem, op);
      end->calc(*data, x, none);
      // Each condition is a rate [rad/s²] or the twist rate [rad/s]; round-off of the terms.
      const double scale = problem.model().powertrain().vehicle.parameters().wheel_radius * 10.0;
      EXPECT_LT(data->values.cwiseAbs().maxCoeff(), 1e-9 * std::max(scale, x.cwiseAbs().maxCoeff()))
          << "at " << factor * c.speed_kmh << " km/h: " << data->values.transpose();
      ++tested;
      // Away from the point: the target gear's steady point (a = 0) at the same speed holds
      // another fuel, and a state off the gear's kinematics has on-coming slip.
      if (std::abs(op.wheel_acceleration) > 1e-3 && !free_engine) {
        const OperatingPoint steady = steadyOperatingPoint(*powertrain, problem.shift().to, factor * c.speed_kmh);
        end->calc(*data, stateOf(problem, steady), none);
        EXPECT_GT(data->values.cwiseAbs().maxCoeff(), 1e-3);
      }
      Eigen::VectorXd off = x;
      off[1] *= 1.01;
      end->calc(*data, off, none);
      EXPECT_GT(data->values.head(problem.shift().on_coming.size()).cwiseAbs().maxCoeff(), 1e-3);
    }
    EXPECT_GE(tested, 2);
  }
}

TEST_F(QuasiSteadyEndTest, AFreeEngineEndHoldsAtAnyEngineSpeedWithTheTwistOfItsConverterTorque) {
  // A power-off upshift's end (EngineEnd::Free): from the quasi-steady point, raise the engine
  // speed; the twist that makes the driveline move rigidly again is found here from the target
  // gear's dynamics directly (turbine and wheel accelerate in proportion, by a secant on the
  // twist), and there the conditions vanish.
  const ShiftProblem problem(*powertrain, shift("4", "5"), 15.0, 0.0, 0.0);
  ASSERT_EQ(problem.engineEnd(), EngineEnd::Free);
  const PowertrainDynamics& gear = problem.targetModel();
  const OperatingPoint& op = problem.end();
  Eigen::VectorXd x = gear.stateFromBodySpeeds(1.1 * op.engine_speed, op.body_speeds, op.torsion, op.wheel_speed);
  const int z = gear.state().torsion(), t = gear.state().turbineSpeed(), w = gear.state().wheelSpeed();
  PowertrainDynamicsData data = gear.createData();
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, problem.demandedFuel());
  const auto imbalance = [&](double twist) {
    x[z] = twist;
    gear.calc(data, x, u, TableBounds::Extend);
    return data.values[t] * x[w] - data.values[w] * x[t];
  };
  double a = op.torsion, b = 1.5 * op.torsion + 1e-4;
  for (int i = 0; i < 50 && std::abs(b - a) > 1e-15 * std::abs(b); ++i) {
    const double fa = imbalance(a), fb = imbalance(b);
    if (fb == fa) break;
    a = b - fb * (b - a) / (fb - fa);
    std::swap(a, b);
  }
  x[z] = b;
  EXPECT_LT(std::abs(imbalance(b)), 1e-9 * std::abs(data.values[t] * x[w]) + 1e-12);
  EXPECT_GT(std::abs(b - op.torsion), 1e-3 * std::abs(op.torsion)) << "the converter torque of the raised engine twists the shaft otherwise";
  // The same state in the shift's coordinates (the on-coming slips zero at the gear's speeds).
  const Eigen::VectorXd x_shift = problem.model().stateFromBodySpeeds(1.1 * op.engine_speed, op.body_speeds, b, op.wheel_speed);
  const auto end = endOf(problem);
  auto end_data = end->createData();
  end->calc(*end_data, x_shift, Eigen::VectorXd(0));
  EXPECT_LT(end_data->values.cwiseAbs().maxCoeff(), 1e-9 * x.cwiseAbs().maxCoeff()) << end_data->values.transpose();
  const ShiftProblem down(*powertrain, shift("5", "4"), 15.0, 0.0, 0.0);
  EXPECT_EQ(down.engineEnd(), EngineEnd::Free) << "a power-off downshift is unfuelled too: the engine is drawn up after it";
  EXPECT_EQ(down.ocp(ShiftObjective::MinTime).u_upper[0], down.demandedFuel()) << "no throttle blip";
  // The rule is the type's: a little fuel that does not cover the engine's friction is power-off
  // too (free, the fuel held at the demand), enough to drive it is power-on (the engine row).
  const ShiftProblem trickle(*powertrain, shift("1", "2"), 6.0, 0.0, 0.01), driven(*powertrain, shift("1", "2"), 6.0, 0.0, 0.1);
  EXPECT_EQ(trickle.type(), ShiftType::PowerOffUpshift);
  EXPECT_EQ(trickle.engineEnd(), EngineEnd::Free);
  const ocp::OcpProblem held = trickle.ocp(ShiftObjective::MinTime);
  EXPECT_EQ(held.u_lower[0], trickle.demandedFuel());
  EXPECT_EQ(held.u_upper[0], trickle.demandedFuel());
  EXPECT_GT(trickle.demandedFuel(), 0.0);
  const ShiftProblem trickle_down(*powertrain, shift("2", "1"), 6.0, 0.0, 0.01);
  EXPECT_EQ(trickle_down.type(), ShiftType::PowerOffDownshift);
  EXPECT_EQ(trickle_down.engineEnd(), EngineEnd::Free);
  EXPECT_EQ(trickle_down.ocp(ShiftObjective::MinTime).u_upper[0], trickle_down.demandedFuel());
  EXPECT_EQ(driven.type(), ShiftType::PowerOnUpshift);
  EXPECT_EQ(driven.engineEnd(), EngineEnd::AtPoint);
  EXPECT_EQ(driven.ocp(ShiftObjective::MinTime).u_lower[0], 0.0) << "a power-on shift may cut the fuel";
}

TEST_F(QuasiSteadyEndTest, JacobianAndHessianMatchFiniteDifferencesOnBothFuelBranches) {
  std::mt19937 generator(5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  bool branches[2] = {false, false};
  const Eigen::VectorXd none(0);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.from + "-" + c.to + " pedal " + std::to_string(c.pedal));
    const ShiftProblem problem(*powertrain, shift(c.from, c.to), c.speed_kmh, 0.0, c.pedal);
    branches[problem.endFuelBranch() == EndFuel::FullLoad] = true;
    const auto end = endOf(problem);
    auto data = end->createData();
    const Eigen::VectorXd scales = problem.stateScale();
    Eigen::VectorXd x = problem.finalState();
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += 0.02 * scales[i] * uniform(generator);  // every term active
    Eigen::VectorXd weights(end->nh());
    for (Eigen::Index i = 0; i < weights.size(); ++i) weights[i] = uniform(generator);
    auto values = [&](const Eigen::VectorXd& at) {
      end->calc(*data, at, none);
      return Eigen::VectorXd(data->values);
    };
    auto gradient = [&](const Eigen::VectorXd& at) {
      end->calcDiff(*data, at, none);
      return Eigen::VectorXd(data->jacobian.transpose() * weights);
    };
    end->calcDiff(*data, x, none);
    const Eigen::MatrixXd jacobian = data->jacobian;
    end->calcHessian(*data, x, none, weights);
    const Eigen::MatrixXd hessian = data->hessian;
    EXPECT_TRUE(hessian.isApprox(hessian.transpose(), 1e-12));
    testing::DifferenceChecker first("Jacobian"), second("Hessian of the weighted sum");
    first.jacobian("final conditions", values, x, scales, jacobian);
    second.jacobian("final conditions", gradient, x, scales, hessian);
    EXPECT_TRUE(first.notVacuous());
    EXPECT_TRUE(second.notVacuous());
  }
  EXPECT_TRUE(branches[0] && branches[1]) << "both fuel branches must be among the cases";
}

TEST_F(QuasiSteadyEndTest, HoldingControlsMoveBothEndsAlongTheirRigidBodyDirection) {
  // At a quasi-steady end, under its holding controls, the shift dynamics move every speed
  // by the same factor a/w_w and keep the twist: f = (a/w_w)·[w_e, q, 0, w_w].
  for (const Case& c : cases) {
    SCOPED_TRACE(c.from + "-" + c.to + " pedal " + std::to_string(c.pedal));
    const ShiftProblem problem(*powertrain, shift(c.from, c.to), c.speed_kmh, 0.0, c.pedal);
    const PowertrainDynamics& m = problem.model();
    PowertrainDynamicsData data = m.createData();
    for (const bool at_start : {true, false}) {
      const OperatingPoint& op = at_start ? problem.start() : problem.end();
      const Eigen::VectorXd& x = at_start ? problem.initialState() : problem.finalState();
      m.calc(data, x, at_start ? problem.initialControl() : problem.finalControl(), TableBounds::Extend);
      Eigen::VectorXd expected = (op.wheel_acceleration / op.wheel_speed) * x;
      expected[m.state().torsion()] = 0.0;
      ASSERT_GT(std::abs(op.wheel_acceleration), 1e-3) << "a quasi-steady point that accelerates";
      EXPECT_LT((data.values.head(m.nx()) - expected).cwiseAbs().maxCoeff(), 1e-9 * x.cwiseAbs().maxCoeff())
          << (at_start ? "start" : "end") << ": f = " << data.values.head(m.nx()).transpose() << ", expected "
          << expected.transpose();
    }
  }
}

TEST_F(QuasiSteadyEndTest, PowerOnAndOffFollowTheEnginesTorqueNotTheTurbines) {
  // Pedal 0 uphill: the vehicle and with it the engine decelerate fast, and the engine's
  // inertia feeds the turbine (its torque is positive), yet no fuel drives anything: power-off.
  const ShiftProblem coasting(*powertrain, shift("1", "2"), 6.0, 10.0, 0.0);
  EXPECT_GT(coasting.start().turbine_torque, 100.0);
  EXPECT_EQ(coasting.type(), ShiftType::PowerOffUpshift);
  EXPECT_EQ(ShiftProblem(*powertrain, shift("2", "1"), 6.0, 0.0, 0.0).type(), ShiftType::PowerOffDownshift);
  EXPECT_EQ(ShiftProblem(*powertrain, shift("2", "1"), 6.0, 0.0, 0.2).type(), ShiftType::PowerOnDownshift);
  EXPECT_EQ(ShiftProblem(*powertrain, shift("1", "2"), 6.0).type(), ShiftType::PowerOnUpshift);  // road load, level
}

}  // namespace
}  // namespace atshift
