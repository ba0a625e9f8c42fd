// The shift problems on the reference powertrain: min T and min A against the reference points
// of docs/model.md §16, every upshift, the trade-off front's shape, warm starts from another
// grid, and an infeasible scenario (the re-simulation is in test_shift_resimulation.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/core/format_number.hpp"
#include "atshift/optimization/infeasibility_verdict.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "support/reference_powertrain.hpp"
#include "support/test_paths.hpp"

namespace atshift {
namespace {

using ShiftOptimizationTest = testing::ReferencePowertrainTest;

TEST_F(ShiftOptimizationTest, MinTimeMatchesTheReferencePoints) {
  // docs/model.md §16, an independent implementation of the same problem (N = 50, 4 RK4 substeps,
  // no stationarity rows on the end intervals): 1-2 at 6 km/h 0.2310 s, 4-5 at 15 km/h 0.1101 s.
  const ShiftProblem p12(*powertrain, shift("1", "2"), 6.0);
  const ShiftSolution s12 = ShiftOptimizer(p12, {}).minTime();
  ASSERT_EQ(s12.solver.status, ocp::SolveStatus::Optimal);
  EXPECT_NEAR(s12.duration, 0.2310, 0.01 * 0.2310);
  const ShiftProblem p45(*powertrain, shift("4", "5"), 15.0);
  const ShiftSolution s45 = ShiftOptimizer(p45, {}).minTime();
  ASSERT_EQ(s45.solver.status, ocp::SolveStatus::Optimal);
  EXPECT_NEAR(s45.duration, 0.1101, 0.01 * 0.1101);
}

TEST_F(ShiftOptimizationTest, MinJerkMatchesTheReferenceFront) {
  // docs/model.md §16: 1-2 at 6 km/h, min A at 0.2315 / 0.232 / 0.233 / 0.234 / 0.236 s =
  // 2.38 / 1.27 / 0.35 / 0.026 / 5e-5. The front falls by five decades over 2 % of duration, so
  // the check is on the logarithm: within 10 % (0.04 decades) at each point.
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  ShiftOptimizer optimizer(problem, {});
  const std::vector<std::pair<double, double>> reference{
      {0.2315, 2.38}, {0.232, 1.27}, {0.233, 0.35}, {0.234, 0.026}, {0.236, 5e-5}};
  const ShiftSolution* previous = nullptr;
  ShiftSolution last;
  for (const auto& [duration, jerk] : reference) {
    SCOPED_TRACE("T = " + std::to_string(duration));
    ShiftSolution s = optimizer.minJerk(duration, previous);
    ASSERT_TRUE(s.converged()) << ocp::toString(s.solver.status);
    EXPECT_NEAR(std::log10(s.jerk_integral), std::log10(jerk), 0.04) << "jerk integral " << s.jerk_integral;
    last = std::move(s);
    previous = &last;
  }
}

// Every upshift of the reference box solves min T: ShiftFormulation.EveryUpshiftSolvesMinTimeWithFrictionHoldingAtEveryRk4Step.

TEST_F(ShiftOptimizationTest, TradeOffFrontHasThePapersShape) {
  for (const auto& [from, to, speed] :
       std::vector<std::tuple<std::string, std::string, double>>{{"1", "2", 6.0}, {"4", "5", 15.0}}) {
    SCOPED_TRACE(from + "-" + to);
    const ShiftProblem problem(*powertrain, shift(from, to), speed);
    ShiftOptimizer optimizer(problem, {});
    const TradeOffFront front = optimizer.tradeOff(8);
    ASSERT_TRUE(front.complete);
    ASSERT_EQ(front.points.size(), 8u);
    for (std::size_t i = 1; i < front.points.size(); ++i) {
      EXPECT_GT(front.points[i].duration, front.points[i - 1].duration);
      EXPECT_LT(front.points[i].jerk_integral, front.points[i - 1].jerk_integral) << "point " << i;
    }
    const double t_min = front.points.front().duration, t_compromise = front.points[front.compromise].duration,
                 t_end = front.points.back().duration;
    EXPECT_LT(t_min, t_compromise);
    EXPECT_LT(t_compromise, t_end);
    // Small increases of duration cut the jerk a lot (paper §4.1).
    EXPECT_LT(t_compromise / t_min - 1.0, 0.05);
    EXPECT_LT(front.points[front.compromise].jerk_integral, 0.5 * front.points.front().jerk_integral);
    EXPECT_FALSE(front.end_definition.empty());
    // Every point after min T is a min-A shift: the end, found as a jerk-bounded min T, is
    // solved again as min A at its duration, with its jerk at most the tolerance.
    for (std::size_t i = 1; i < front.points.size(); ++i)
      EXPECT_EQ(front.points[i].objective, ShiftObjective::MinJerk) << "point " << i;
    EXPECT_NE(front.end_definition.find("in one jerk-bounded min T"), std::string::npos) << front.end_definition;
    EXPECT_LE(front.points.back().jerk_integral,
              ShiftSolveOptions{}.jerk_tolerance_relative * front.points.front().jerk_integral * (1.0 + 1e-4));
  }
}

TEST_F(ShiftOptimizationTest, WarmStartFromAnotherGridIsResampled) {
  const ShiftProblem problem(*powertrain, shift("1", "2"), 6.0);
  const ShiftSolution coarse = ShiftOptimizer(problem, {}).minTime();
  ASSERT_TRUE(coarse.converged());
  const ocp::GridTrajectory fine = ShiftOptimizer::resample(coarse.grid, 100);
  ASSERT_EQ(fine.U.cols(), 100);
  for (int k = 0; k <= 50; ++k) EXPECT_LE((fine.X.col(2 * k) - coarse.grid.X.col(k)).cwiseAbs().maxCoeff(), 1e-12);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(fine.U.col(k), coarse.grid.U.col(k / 2));
  ShiftSolveOptions options;
  options.intervals = 100;
  const ShiftSolution solution = ShiftOptimizer(problem, options).minTime(&coarse);
  EXPECT_TRUE(solution.converged()) << ocp::toString(solution.solver.status);
}

TEST_F(ShiftOptimizationTest, TooWeakOnComingElementIsReportedInfeasibleWithItsTorqueBeforeAnySolve) {
  // K3 at 300 N·m cannot hold gear 2 at the end of the shift: no feasible shift exists, and the
  // statics of gear 2 say so at once (infeasibility_verdict.hpp), with K3's torque at the end
  // point, independently of the optimiser (the gear's steady point).
  Powertrain weak = *powertrain;
  Gearbox box = weak.gearbox();
  const int K3 = box.findElement("K3");
  box.elements[K3].capacity = 300.0;
  weak.setGearbox(box);
  const ShiftProblem problem(weak, shift("1", "2"), 6.0);
  const ShiftSolution s = ShiftOptimizer(problem, {}).minTime();
  EXPECT_FALSE(s.converged());
  EXPECT_EQ(s.solver.status, ocp::SolveStatus::Infeasible) << ocp::toString(s.solver.status);
  EXPECT_EQ(s.attempts, 0);
  EXPECT_EQ(s.total_iterations, 0);
  const OperatingPoint end = steadyOperatingPoint(weak, shift("1", "2").to, 6.0);
  const std::vector<int>& engaged = box.gears[shift("1", "2").to].engaged;
  const double hold = std::abs(end.reaction_torques[std::find(engaged.begin(), engaged.end(), K3) - engaged.begin()]);
  ASSERT_GT(hold, 300.0);
  EXPECT_NE(s.message.find("K3 must hold " + formatMessage("%.4g", hold) + " N·m at gear 2 at 6 km/h (the shift's end), "
                           "its capacity is 300 N·m"),
            std::string::npos)
      << s.message;
  // At its file capacity K3 holds the end, and no such verdict is given.
  EXPECT_EQ(endsBeyondCapacity(ShiftProblem(*powertrain, shift("1", "2"), 6.0)), "");
}

}  // namespace
}  // namespace atshift
