// The one shift interface (solve_shift.hpp, shift_result.hpp, shift_control.hpp): which control
// a shift runs under, what a request is refused for (before any solve), and a torque-controlled
// result's figures against the trajectory it carries, recomputed here from its samples: the
// energies by the trapezoidal rule over the dissipated power, the peak reactions, the end speed,
// and a free engine's excess against the quasi-steady point found by quasi_steady_point.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/solve_shift.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "support/reference_powertrain.hpp"

namespace atshift {
namespace {

const Powertrain& actuatedHauler() {
  static const Powertrain pt = loadPowertrain(std::string(ATSHIFT_GEARBOX_DIR) + "/a40g-hauler-actuated.yaml");
  return pt;
}

/// The item of the ShiftRequestError `f` throws, or "(nothing thrown)".
template <class F>
std::string refusedItem(F&& f) {
  try {
    f();
  } catch (const ShiftRequestError& e) {
    return e.item;
  }
  return "(nothing thrown)";
}

class SolveShiftTest : public testing::ReferencePowertrainTest {
 protected:
  /// A coarse grid: what is tested is the result's plumbing, not the optimum's accuracy.
  static ShiftRequest coarse(ShiftObjective objective = ShiftObjective::MinTime) {
    ShiftRequest r;
    r.objective = objective;
    r.options.intervals = 20;
    return r;
  }
};

TEST_F(SolveShiftTest, TheControlFollowsTheGearboxUnlessTheRequestSaysOtherwise) {
  const Shift& one_two = shift("1", "2");
  const Gearbox& ideal = powertrain->gearbox();
  const Gearbox& actuated = actuatedHauler().gearbox();
  const Shift& actuated_one_two = *actuatedHauler().gearTable().findShift(actuated, "1", "2");
  EXPECT_EQ(resolveControl(ideal, one_two, ShiftControl::Auto), ShiftControl::Torque) << "no actuators: torque control";
  EXPECT_EQ(resolveControl(actuated, actuated_one_two, ShiftControl::Auto), ShiftControl::Pressure);
  EXPECT_EQ(resolveControl(actuated, actuated_one_two, ShiftControl::Torque), ShiftControl::Torque);
  EXPECT_EQ(resolveControl(actuated, actuated_one_two, ShiftControl::Pressure), ShiftControl::Pressure);
  EXPECT_EQ(refusedItem([&] { resolveControl(ideal, one_two, ShiftControl::Pressure); }), "actuators");
  // One acting element without its actuator: Auto refuses too (the gearbox declares actuators),
  // naming the element; a shift that does not use it is not refused.
  Gearbox partial = actuated;
  const int k3 = partial.findElement("K3");
  partial.elements[k3].actuator.reset();
  try {
    resolveControl(partial, actuated_one_two, ShiftControl::Auto);
    ADD_FAILURE() << "K3 has no actuator: expected a refusal";
  } catch (const ShiftRequestError& e) {
    EXPECT_EQ(e.item, "actuators");
    EXPECT_NE(std::string(e.what()).find("K3"), std::string::npos) << e.what();
  }
  const Shift* other = nullptr;
  for (const Shift& s : actuatedHauler().gearTable().upshifts)
    if (std::find(s.on_coming.begin(), s.on_coming.end(), k3) == s.on_coming.end() &&
        std::find(s.off_going.begin(), s.off_going.end(), k3) == s.off_going.end())
      other = &s;
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(resolveControl(partial, *other, ShiftControl::Auto), ShiftControl::Pressure);
}

TEST_F(SolveShiftTest, ARequestTheShiftCannotTakeIsRefusedByItsItemBeforeAnySolve) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  ShiftRequest r = coarse(ShiftObjective::MinJerk);
  for (double duration : {0.0, -0.1, 10.5, std::nan("")}) {
    r.duration = duration;
    EXPECT_EQ(refusedItem([&] { solveShift(problem, r); }), "duration") << duration;
  }
  r = coarse(ShiftObjective::JerkFloor);  // a step of zero-jerk's search, not a request
  EXPECT_EQ(refusedItem([&] { solveShift(problem, r); }), "objective");
  EXPECT_EQ(refusedItem([&] { solveFront(problem, 2, coarse()); }), "points");
  EXPECT_EQ(refusedItem([&] { solveFront(problem, 101, coarse()); }), "points");
  // Under pressure control: no zero-jerk objective, no sync end, no duration the grid cannot take.
  const ShiftProblem actuated(actuatedHauler(), *actuatedHauler().gearTable().findShift(actuatedHauler().gearbox(), "1", "2"), 6.0);
  EXPECT_EQ(refusedItem([&] { solveShift(actuated, coarse(ShiftObjective::ZeroJerk)); }), "objective");
  r = coarse();
  r.options.end = ShiftEnd::Sync;
  EXPECT_EQ(refusedItem([&] { solveShift(actuated, r); }), "end");
  EXPECT_EQ(refusedItem([&] { solveFront(actuated, 3, r); }), "end");
  r = coarse(ShiftObjective::MinJerk);
  r.duration = 0.1;  // shorter than the fill
  EXPECT_EQ(refusedItem([&] { solveShift(actuated, r); }), "duration");
  // The pressure-controlled solves' settings are the request's: the inertia phase's intervals,
  // the RK4 steps where given (4 where chosen), Ipopt's print level, limit, options file and stop.
  ShiftSolveOptions given = coarse().options;
  EXPECT_EQ(pressureSolveOptions(given).grid.inertia_intervals, 20);
  EXPECT_EQ(pressureSolveOptions(given).grid.substeps, ActuatedShiftProblem::Grid{}.substeps);
  given.substeps = 7;
  given.ipopt.print_level = 3;
  given.ipopt.max_iterations = 123;
  given.ipopt.options_file = "my.opt";
  given.ipopt.stop_requested = [] { return true; };
  const ActuatedShiftSolveOptions a = pressureSolveOptions(given);
  EXPECT_EQ(a.grid.substeps, 7);
  EXPECT_EQ(a.print_level, 3);
  EXPECT_EQ(a.max_iterations, 123);
  EXPECT_EQ(a.ipopt_options_file, "my.opt");
  ASSERT_TRUE(a.stop_requested);
  EXPECT_TRUE(a.stop_requested());
}

TEST_F(SolveShiftTest, ATorqueControlledResultSaysWhatItsTrajectoryShows) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  const ShiftResult r = solveShift(problem, coarse());
  ASSERT_EQ(r.control, ShiftControl::Torque);
  ASSERT_TRUE(r.optimal()) << r.statusName() << ": " << r.message;
  ASSERT_TRUE(r.torque.has_value());
  EXPECT_FALSE(r.pressure.has_value());
  EXPECT_EQ(r.statusName(), ocp::toString(ocp::SolveStatus::Optimal));
  const SampledTrajectory& tr = r.torque->trajectory;
  const PowertrainDynamics& m = r.problem->model();
  const OutputLayout& y = m.outputs();
  const Gearbox& box = powertrain->gearbox();
  ASSERT_GT(tr.t.size(), 20u);
  // Timing: the one phase ends at t_f, which is what min T minimised; sync before it.
  EXPECT_NEAR(r.timing.duration, tr.t.back(), 1e-12);
  ASSERT_EQ(r.timing.phases.size(), 1u);
  EXPECT_EQ(r.timing.phases[0].intervals, 20);
  EXPECT_GE(r.timing.phases[0].substeps, ShiftSolveOptions::kMinimumSubsteps);
  EXPECT_EQ(r.timing.phase("settle"), nullptr);
  ASSERT_TRUE(r.timing.steady.has_value());
  EXPECT_DOUBLE_EQ(*r.timing.steady, r.timing.duration);
  EXPECT_GT(r.timing.sync, 0.0);
  EXPECT_LE(r.timing.sync, r.timing.duration);
  // Energies per slipping element, by name: ∫ P dt over the samples, by the trapezoidal rule on
  // each step with the step's own control at both ends (the model evaluated here at the step's end
  // state: a sample holds the next interval's control), against the metrics' rule on the RK4 steps.
  ASSERT_EQ(r.metrics.dissipated_energy.size(), static_cast<std::size_t>(m.state().s));
  PowertrainDynamicsData data = m.createData();
  for (int k = 0; k < m.state().s; ++k) {
    double energy = 0.0;
    for (std::size_t i = 1; i < tr.t.size(); ++i) {
      m.calc(data, tr.x.col(i), tr.u.col(i - 1), TableBounds::Extend);
      const double end_power = data.values[m.nx() + y.dissipatedPower(k)];
      energy += 0.5 * (tr.t[i] - tr.t[i - 1]) * (end_power + tr.y(y.dissipatedPower(k), i - 1));
    }
    EXPECT_EQ(r.metrics.dissipated_energy[k].name, box.elements[m.slipping()[k]].name);
    EXPECT_NEAR(r.metrics.dissipated_energy[k].value, energy, 5e-4 * std::abs(energy)) << r.metrics.dissipated_energy[k].name;
    EXPECT_EQ(r.replay.negative_dissipation[k].name, r.metrics.dissipated_energy[k].name);
  }
  // Peak reactions per held element, by name: the largest |reaction| over the samples.
  ASSERT_EQ(r.metrics.peak_reaction.size(), static_cast<std::size_t>(y.L));
  for (int l = 0; l < y.L; ++l) {
    EXPECT_EQ(r.metrics.peak_reaction[l].name, box.elements[m.locked()[l]].name);
    EXPECT_NEAR(r.metrics.peak_reaction[l].value, tr.y.row(y.reactionTorque(l)).cwiseAbs().maxCoeff(),
                1e-9 * r.metrics.peak_reaction[l].value);
  }
  // The end: the vehicle's speed at the last sample; road load, so no engine end.
  ASSERT_TRUE(r.end.speed_kmh.has_value());
  EXPECT_NEAR(*r.end.speed_kmh, powertrain->vehicle.speedKmhFromWheelSpeed(tr.x(m.state().wheelSpeed(), tr.t.size() - 1)), 1e-9);
  EXPECT_FALSE(r.end.engine_end.has_value());
  // What it cost: every solve counted, the last one's within.
  EXPECT_GE(r.statistics.attempts, 1);
  EXPECT_GE(r.statistics.total_iterations, r.statistics.iterations);
  EXPECT_GE(r.statistics.total_wall_time, r.statistics.wall_time);
  EXPECT_EQ(r.statistics.intervals, 20);
  EXPECT_TRUE(r.statistics.substeps_chosen);
}

TEST_F(SolveShiftTest, APowerOffPedalShiftSaysHowFarItsFreeEngineEndsFromItsQuasiSteadySpeed) {
  // Uphill on a trickle of fuel: the grade and the demand both enter the quasi-steady point.
  const double grade = 2.0, pedal = 0.01;
  const ShiftProblem problem(*powertrain, shift("5", "4"), 15.0, grade, pedal);
  ASSERT_EQ(problem.engineEnd(), EngineEnd::Free);
  ShiftRequest request = coarse();
  request.options.intervals = 10;  // the end's plumbing, not the optimum, is under test
  const ShiftResult r = solveShift(problem, request);
  ASSERT_TRUE(r.optimal()) << r.statusName() << ": " << r.message;
  EXPECT_FALSE(r.timing.steady.has_value()) << "a free engine settles after the shift";
  ASSERT_TRUE(r.end.engine_end.has_value());
  EXPECT_EQ(*r.end.engine_end, EngineEnd::Free);
  ASSERT_TRUE(r.end.speed_kmh && r.end.engine_excess);
  const ocp::GridTrajectory& grid = r.torque->grid;
  const Eigen::VectorXd end = problem.targetState(grid.X.col(grid.X.cols() - 1));
  const double end_speed = powertrain->vehicle.speedKmhFromWheelSpeed(end[problem.targetModel().state().wheelSpeed()]);
  EXPECT_NEAR(*r.end.speed_kmh, end_speed, 1e-9);
  EXPECT_GT(problem.demandedFuel(), 0.0);
  const OperatingPoint op = quasiSteadyOperatingPoint(*powertrain, problem.shift().to, end_speed, problem.demandedFuel(), grade);
  EXPECT_NEAR(*r.end.engine_excess, end[StateLayout::engineSpeed()] - op.engine_speed, 1e-9);
  EXPECT_GT(std::abs(*r.end.engine_excess), 1.0) << "a free engine does not end on its quasi-steady speed";
}

}  // namespace
}  // namespace atshift
