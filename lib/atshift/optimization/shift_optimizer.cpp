#include "atshift/optimization/shift_optimizer.hpp"

#include "atshift/ocp/grid_resampling.hpp"
#include "atshift/optimization/grid_replay.hpp"
#include "atshift/optimization/min_time_diagnosis.hpp"
#include "atshift/optimization/min_time_ladder.hpp"
#include "atshift/optimization/objective_solves.hpp"
#include "atshift/optimization/shift_metrics.hpp"
#include "atshift/optimization/trade_off_front.hpp"

namespace atshift {

ShiftOptimizer::ShiftOptimizer(const ShiftProblem& problem, ShiftSolveOptions options)
    : solver_(problem, std::move(options)) {}

ShiftSolution ShiftOptimizer::minTime(const ShiftSolution* warm) { return minTimeLadder(solver_, warm); }

ShiftSolution ShiftOptimizer::minTimeFrom(const ShiftSolution& start, int max_iterations) {
  return minTimeFromStart(solver_, start, max_iterations);
}

ShiftSolution ShiftOptimizer::minTimeInTwoStages(const ShiftSolution& sync_ended) {
  return minTimeInTwoStagesFrom(solver_, sync_ended);
}

ShiftSolution ShiftOptimizer::minJerk(double duration, const ShiftSolution* warm) {
  return minJerkAt(solver_, duration, warm, options().ipopt.max_iterations);
}

ShiftSolution ShiftOptimizer::zeroJerk(const ShiftSolution* warm) { return zeroJerkFrom(solver_, warm); }

ShiftSolution ShiftOptimizer::jerkBoundedMinTimeFrom(double jerk_bound, const ShiftSolution& start, int max_iterations) {
  return jerkBoundedMinTime(solver_, jerk_bound, start, max_iterations, solver_.findings().duration_upper);
}

ShiftSolution ShiftOptimizer::jerkFloor(const ShiftSolution& shortest, double longest, int max_iterations) {
  return jerkFloorFrom(solver_, shortest, longest, max_iterations);
}

ShiftSolution ShiftOptimizer::endOfFront(const ShiftSolution& min_time, std::string* definition,
                                         const std::function<void(const std::string&)>& progress, FrontEndFirst first) {
  return endOfFrontFrom(solver_, min_time, definition, progress, first);
}

TradeOffFront ShiftOptimizer::tradeOff(int points, const std::function<void(const std::string&)>& progress) {
  return tradeOffFront(solver_, points, progress);
}

ocp::GridTrajectory ShiftOptimizer::resample(const ocp::GridTrajectory& coarse, int intervals) {
  return ocp::resampleGrid(coarse, intervals);
}

std::string ShiftOptimizer::slipsAgainstTheirDirections(const ocp::GridTrajectory& grid) const {
  return atshift::slipsAgainstTheirDirections(problem(), grid);
}

void ShiftOptimizer::replay(ShiftSolution& solution) const { replayShift(problem(), solution); }

SimulationResult ShiftOptimizer::replaySimulation(const ShiftSolution& solution) const {
  return replayGrid(problem(), solution.grid);
}

double ShiftOptimizer::synchronisationTime(const SampledTrajectory& trajectory, const PowertrainDynamics& model,
                                           int off_going) {
  return atshift::synchronisationTime(trajectory, model, off_going);
}

}  // namespace atshift
