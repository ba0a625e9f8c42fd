// Loads and load limits (docs/model.md §15 "Load limits", §18 "Loads"; issue 32 item 4): the
// gearsets' tooth forces against a hand-computed torque balance, the limits' validation, their
// exact derivatives in the NLP, and min T under a drive-shaft torque limit, re-simulated between
// the nodes by the replay's independent Dormand–Prince integrator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>

#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "support/nlp_finite_difference.hpp"
#include "support/reference_powertrain.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using ShiftLoadsTest = testing::ReferencePowertrainTest;

/// The reference powertrain without the bundled load limits, with a drive-shaft torque limit (and
/// its line, for messages).
Powertrain withShaftLimit(const Powertrain& pt, double limit) {
  Powertrain limited = withoutLoadLimits(pt);
  DrivelineParameters p = pt.driveline.parameters();
  p.shaft_torque_limit = limit;
  p.shaft_torque_limit_line = 33;
  limited.driveline = DrivelineModel(p);
  return limited;
}

TEST_F(ShiftLoadsTest, ToothForceIsTheTorqueBalanceOfTheOutputSetAtASteadyPoint) {
  // Gears 1 and 3 hold B5 (the sun S5 of P5) and leave K3 open: the output carrier C5 is then
  // loaded by the final drive and P5 alone. At a steady point (no acceleration) its balance is
  //   0 = −T_f − (S+R)·F_5    (carrier C5),    0 = tau_B5 + S·F_5    (sun S5 on B5),
  // so F_5 = −T_w/(gamma_fd·(S+R)) and tau_B5 = S·T_w/(gamma_fd·(S+R)), closed forms with S =
  // 0.072 m, R = 0.16 m (the set's radii in the gearbox file).
  const Gearbox& box = powertrain->gearbox();
  const int P5 = 4;
  ASSERT_EQ(box.gearsets[P5].name, "P5");
  const double S = 0.072, R = 0.160, gamma = powertrain->driveline.finalDrive();
  for (const std::string gear : {"1", "3"}) {
    SCOPED_TRACE("gear " + gear);
    const int g = box.findGear(gear);
    const OperatingPoint op = steadyOperatingPoint(*powertrain, g, 8.0);
    const PowertrainDynamics m = PowertrainDynamics::inGear(*powertrain, g);
    PowertrainDynamicsData data = m.createData();
    m.calc(data, op.state, op.control);
    const OutputLayout& y = m.outputs();
    const double T_w = data.y(m.nx())[y.wheelTorque()];
    ASSERT_GT(T_w, 1e4);  // the road load of 70 t at 8 km/h
    const double F = data.y(m.nx())[y.toothForce(P5)];
    EXPECT_NEAR(F, -T_w / (gamma * (S + R)), 1e-9 * std::abs(F));
    int B5 = -1;
    for (int l = 0; l < y.L; ++l)
      if (box.elements[m.locked()[l]].name == "B5") B5 = l;
    ASSERT_GE(B5, 0);
    EXPECT_NEAR(data.y(m.nx())[y.reactionTorque(B5)], S * T_w / (gamma * (S + R)), 1e-9 * S * std::abs(F));
    // A steady point: the speeds do not change (so no inertia enters the balance).
    EXPECT_LT(data.f(m.nx()).tail(m.nx() - 1).cwiseAbs().maxCoeff(), 1e-6);
  }
}

TEST_F(ShiftLoadsTest, LimitsAreReadCheckedAndDropped) {
  const std::string text = testing::readText(testing::referencePowertrain());
  const std::string key = "  shaft_damping: 2.0e4\n";
  ASSERT_NE(text.find(key), std::string::npos);
  auto withLimit = [&](const std::string& value) {
    std::string t = text;
    t.replace(t.find(key), key.size(), key + "  shaft_torque_limit: " + value + "\n");
    return t;
  };
  const Powertrain limited = parsePowertrain(withLimit("9.0e4"), "limited.yaml", testing::gearboxPath(""));
  ASSERT_TRUE(limited.driveline.parameters().shaft_torque_limit);
  EXPECT_EQ(*limited.driveline.parameters().shaft_torque_limit, 9.0e4);
  const int line = limited.driveline.parameters().shaft_torque_limit_line;
  EXPECT_GT(line, 0);
  for (const std::string bad : {"0", "-5", ".inf", "2e8"}) {
    try {
      parsePowertrain(withLimit(bad), "bad.yaml", testing::gearboxPath(""));
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "bad.yaml");
      EXPECT_EQ(e.line(), line);
      EXPECT_EQ(e.item(), "driveline.shaft_torque_limit") << e.what();
    }
  }
  // A limit below the shift's own start (gear 1's road load at 6 km/h, about 2.5e4 N·m) is
  // rejected with both numbers; one between the two ends' loads too, at the end.
  const Powertrain tight = withShaftLimit(*powertrain, 1.0e4);
  try {
    ShiftProblem(tight, shift("1", "2"), 6.0);
    ADD_FAILURE() << "accepted";
  } catch (const LoadLimitBelowEnd& e) {
    EXPECT_EQ(e.item(), "driveline.shaft_torque_limit");
    EXPECT_EQ(e.line(), 33);
    EXPECT_NE(e.detail().find("the limit 10000 N*m is below the drive-shaft torque |T_w| = "), std::string::npos) << e.what();
    EXPECT_NE(e.detail().find(" at the start of shift 1-2 at 6 km/h, road load"), std::string::npos) << e.what();
  }
  // The 4-5 at 15 km/h, pedal 1, starts in gear 4 at |T_w| = 5.57e4 and ends in gear 5 at
  // 6.17e4 N·m: a limit between the two passes the start and is rejected at the end.
  const ShiftProblem kickdown(withoutLoadLimits(*powertrain), shift("4", "5"), 15.0, 0.0, 1.0);
  PowertrainDynamicsData ends = kickdown.model().createData();
  kickdown.model().calc(ends, kickdown.initialState(), kickdown.initialControl());
  const double start_load = std::abs(ends.y(kickdown.model().nx())[kickdown.model().outputs().wheelTorque()]);
  kickdown.model().calc(ends, kickdown.finalState(), kickdown.finalControl());
  const double end_load = std::abs(ends.y(kickdown.model().nx())[kickdown.model().outputs().wheelTorque()]);
  ASSERT_GT(end_load, 1.05 * start_load);
  try {
    ShiftProblem(withShaftLimit(*powertrain, 0.5 * (start_load + end_load)), shift("4", "5"), 15.0, 0.0, 1.0);
    ADD_FAILURE() << "accepted";
  } catch (const LoadLimitBelowEnd& e) {
    EXPECT_NE(e.detail().find(" at the end of shift 4-5 at 15 km/h, pedal 1"), std::string::npos) << e.what();
  }
  // Tooth forces: the gearbox file's key per set, checked alike.
  const std::string box_text = testing::readText(testing::referenceGearbox());
  const std::string p5 = "ring_radius: 0.160, tooth_force_limit: 1.1e5}\nshift_elements";
  ASSERT_NE(box_text.find(p5), std::string::npos);
  auto boxWith = [&](const std::string& value) {
    std::string t = box_text;
    t.replace(t.find(p5), p5.size(), "ring_radius: 0.160, tooth_force_limit: " + value + "}\nshift_elements");
    return t;
  };
  EXPECT_EQ(*parseGearbox(boxWith("1.5e5"), "box.yaml").gearsets[4].tooth_force_limit, 1.5e5);
  try {
    parseGearbox(boxWith("-1"), "box.yaml");
    ADD_FAILURE() << "a negative tooth-force limit accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.item(), "gearsets.P5.tooth_force_limit") << e.what();
  }
  Powertrain sets = withoutLoadLimits(*powertrain);
  sets.setGearbox(parseGearbox(boxWith("1.0e3"), "box.yaml"));
  try {
    ShiftProblem(sets, shift("1", "2"), 6.0);
    ADD_FAILURE() << "accepted";
  } catch (const LoadLimitBelowEnd& e) {
    EXPECT_EQ(e.file(), "box.yaml");
    EXPECT_EQ(e.item(), "gearsets.P5.tooth_force_limit");
    EXPECT_NE(e.detail().find("the limit 1000 N is below the set's tooth force |F| = "), std::string::npos) << e.what();
  }
  // --no-load-limits: none left, and the problem has none of their rows.
  const Powertrain dropped = withoutLoadLimits(sets);
  EXPECT_TRUE(hasLoadLimits(sets));
  EXPECT_FALSE(hasLoadLimits(dropped));
  EXPECT_FALSE(hasLoadLimits(withoutLoadLimits(limited)));
  const ShiftProblem unlimited(dropped, shift("1", "2"), 6.0);
  const ShiftProblem shaft(withShaftLimit(*powertrain, 1.0e5), shift("1", "2"), 6.0);
  EXPECT_EQ(shaft.ocp(ShiftObjective::MinTime).path_constraints.size(),
            unlimited.ocp(ShiftObjective::MinTime).path_constraints.size() + 1);
}

TEST_F(ShiftLoadsTest, LoadLimitRowsHaveExactDerivatives) {
  // A shaft limit (state only: at the RK4 stage points) and every set's tooth-force limit (with
  // the controls: both ends of each interval), in the NLP at a perturbed guess of a 1-2 and a 5-4.
  Powertrain limited = withShaftLimit(*powertrain, 2.0e5);
  Gearbox box = limited.gearbox();
  for (Gearset& set : box.gearsets) set.tooth_force_limit = 1.0e6;
  limited.setGearbox(box);
  std::mt19937 generator(7);
  for (const auto& [from, to, speed] : std::vector<std::tuple<std::string, std::string, double>>{{"1", "2", 6.0}, {"5", "4", 15.0}}) {
    SCOPED_TRACE(from + "-" + to);
    const ShiftProblem problem(limited, *limited.gearTable().findShift(limited.gearbox(), from, to), speed);
    const ShiftProblem plain(withoutLoadLimits(*powertrain), shift(from, to), speed);
    ocp::MultipleShooting nlp(problem.ocp(ShiftObjective::MinTime), {3, 2});
    ocp::MultipleShooting without(plain.ocp(ShiftObjective::MinTime), {3, 2});
    EXPECT_GT(nlp.numConstraints(), without.numConstraints() + 3 * 5);  // the limits' rows are there
    testing::expectExactShiftNlpDerivatives(nlp, problem.linearGuess(3, 0.2), generator);
  }
}

TEST_F(ShiftLoadsTest, AShaftTorqueLimitHoldsBetweenTheNodesAndMinTimeRisesAsItTightens) {
  // 4-5 at 15 km/h, road load, N = 20: min T without a limit, then with two limits between the
  // ends' own |T_w| and the unlimited peak, each from the previous solution. The replay (the
  // simulator's adaptive Dormand–Prince at 1e-10, independent of the NLP's RK4) keeps each limit
  // between the nodes to 1e-6 (measured 4e-8 over), and min T rises as the limit falls (0.11033,
  // 0.11071, 0.11099 s). (Imposed at the nodes only, the limit holds as well here: the shaft's
  // peaks fall on the nodes in this shift, so that mutation is equivalent on it.)
  ShiftSolveOptions options;
  options.intervals = 20;
  const ShiftProblem free_problem(withoutLoadLimits(*powertrain), shift("4", "5"), 15.0);
  const ShiftSolution free_shift = ShiftOptimizer(free_problem, options).minTime();
  ASSERT_TRUE(free_shift.converged()) << free_shift.message;
  const double peak = free_shift.loads.shaft_torque.value;
  PowertrainDynamicsData data = free_problem.model().createData();
  double ends = 0.0;
  for (const auto& [x, u] : {std::pair{free_problem.initialState(), free_problem.initialControl()},
                             std::pair{free_problem.finalState(), free_problem.finalControl()}}) {
    free_problem.model().calc(data, x, u);
    ends = std::max(ends, std::abs(data.y(free_problem.model().nx())[free_problem.model().outputs().wheelTorque()]));
  }
  ASSERT_GT(peak, 1.3 * ends) << "the unlimited shift must load the shaft above its ends for the limit to bite";
  double previous_duration = free_shift.duration;
  const ShiftSolution* warm = &free_shift;
  ShiftSolution last;
  for (double fraction : {0.6, 0.3}) {
    const double limit = ends + fraction * (peak - ends);
    SCOPED_TRACE("limit " + std::to_string(limit));
    const ShiftProblem problem(withShaftLimit(*powertrain, limit), shift("4", "5"), 15.0);
    ShiftOptimizer optimizer(problem, options);
    ShiftSolution s = optimizer.minTime(warm);
    ASSERT_TRUE(s.converged()) << s.message;
    EXPECT_LE(s.loads.shaft_torque.value, limit * (1.0 + 1e-6));
    EXPECT_GT(s.duration, previous_duration * (1.0 + 1e-3));
    const SimulationResult replay = optimizer.replaySimulation(s);
    double replayed = 0.0;
    for (const SimulationSample& sample : replay.samples) replayed = std::max(replayed, std::abs(sample.wheel_torque));
    EXPECT_LE(replayed, limit * (1.0 + 1e-6)) << "replayed peak " << replayed;  // measured 1 + 4e-8
    EXPECT_GT(replayed, limit * 0.98) << "the limit is active";
    previous_duration = s.duration;
    last = std::move(s);
    warm = &last;
  }
}

TEST_F(ShiftLoadsTest, UnderTheBundledLimitsTheKickdownsInputNoLongerFallsBeforeItFlares) {
  // The 5-4 kickdown at 15 km/h, pedal 1 (issue 32): without limits min T pulls the input down
  // from 128.3 to 99.1 rad/s by braking the output through the shaft (B3 at its 12 000 N·m, T_w
  // down to -72.7 kN·m) before it flares; under the bundled limits P2's tooth force (38 kN, its
  // static load at the rated input times 1.25) is the active one, and the input dips by a few
  // rad/s only: at N = 25, T = 0.1919 s, 128.3 -> 125.7 rad/s, T_w >= -31.4 kN·m, the output's
  // drop 23.0 rad/s (N = 50: 0.1898 s against 0.1641 s without limits). It still dips, and T_w
  // still reverses: the limits bound magnitudes, not the sign of T_w.
  ShiftSolveOptions options;
  options.intervals = 25;
  const ShiftProblem problem(*powertrain, shift("5", "4"), 15.0, 0.0, 1.0);
  const ShiftSolution s = ShiftOptimizer(problem, options).minTime();
  ASSERT_TRUE(s.converged()) << s.message;
  const int input = problem.model().outputs().bodySpeed(powertrain->gearbox().input);
  const Eigen::RowVectorXd w_in = s.trajectory.y.row(input);
  EXPECT_GT(w_in.minCoeff(), w_in[0] - 5.0);
  EXPECT_GT(w_in[w_in.size() - 1], w_in[0] + 30.0);  // it flares to the gear-4 speed
  EXPECT_LE(s.loads.tooth_force[1].value, 3.8e4 * (1.0 + 1e-6));
  EXPECT_GT(s.loads.shaft_torque_min, -0.6 * 72.7e3);
}

}  // namespace
}  // namespace atshift
