#include "atshift/optimization/solve_shift.hpp"

#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "atshift/optimization/actuated_shift_optimizer.hpp"
#include "atshift/optimization/continuation_ladder.hpp"
#include "atshift/optimization/shift_optimizer.hpp"

namespace atshift {

void checkShiftRequest(const ShiftRequest& r) {
  if (r.objective != ShiftObjective::MinTime && r.objective != ShiftObjective::MinJerk && r.objective != ShiftObjective::ZeroJerk)
    throw ShiftRequestError("objective", std::string("expected min-time, min-jerk or zero-jerk, got '") + toString(r.objective) + "'");
  if (r.objective == ShiftObjective::MinJerk && !(std::isfinite(r.duration) && r.duration > 0.0 && r.duration <= ShiftRequest::kLongestDuration))
    throw ShiftRequestError("duration", "min-jerk needs a shift duration in (0, 10] s");
}

namespace {

/// A fixed duration that the substeps asked for cannot resolve is the request's to change.
template <class Solve>
auto withSubstepsChecked(Solve&& solve) {
  try {
    return solve();
  } catch (const UnsafeStepError& e) {
    throw ShiftRequestError("substeps", e.what());
  }
}

ShiftResult solveUnderTorqueControl(std::shared_ptr<const ShiftProblem> problem, const ShiftRequest& r) {
  ShiftOptimizer optimizer(*problem, r.options);
  std::string definition;
  double continued_from = std::numeric_limits<double>::quiet_NaN();  // the easier cell's speed, where min T was found by continuation
  ShiftSolution solution = withSubstepsChecked([&] {
    // min T from nothing, and where it fails as a method, by continuation from an easier cell of
    // the same shift (continuation_ladder.hpp) before its failure stands.
    ShiftSolution min_time = minTimeWithContinuation(optimizer, {}, &continued_from);
    if (r.objective == ShiftObjective::MinTime) return min_time;
    // A fixed duration is its own problem: it starts from min T where that converged, and from
    // the linear guess where it did not (min T failing says nothing of a longer shift).
    if (r.objective == ShiftObjective::MinJerk) return optimizer.minJerk(r.duration, min_time.converged() ? &min_time : nullptr);
    if (!min_time.converged()) return min_time;
    return optimizer.endOfFront(min_time, &definition, r.progress);
  });
  ShiftResult result = torqueResult(std::move(problem), std::move(solution), r.options);
  result.end_definition = definition;
  if (std::isfinite(continued_from)) result.continued_from_kmh = continued_from;
  return result;
}

ShiftResult solveUnderPressureControl(const ShiftProblem& shift, const ShiftRequest& r) {
  if (r.objective == ShiftObjective::ZeroJerk)
    throw ShiftRequestError("objective",
                            "zero-jerk (the end of the front) is torque-controlled only: under pressure control the end is "
                            "the trade-off front's last point, or solve the shift under torque control");
  const ActuatedShiftSolveOptions options = pressureSolveOptions(r.options);
  const auto problem = std::make_shared<const ActuatedShiftProblem>(shift);
  // A duration the problem cannot take is the request's to change: checked before any solve.
  if (r.objective == ShiftObjective::MinJerk) {
    try {
      problem->minJerk(r.duration, options.grid, {r.duration, r.duration});  // the steps follow the duration (Reach)
    } catch (const std::invalid_argument& e) {
      throw ShiftRequestError("duration", e.what());
    }
  }
  const ActuatedShiftOptimizer optimizer(*problem, options);
  ActuatedShiftSolution solution = optimizer.minTime();
  // Min A starts from min T where that converged (a longer shift is min T stretched).
  if (r.objective == ShiftObjective::MinJerk) {
    if (solution.converged()) {
      solution = optimizer.minJerk(r.duration, solution);
    } else {
      solution.objective = ShiftObjective::MinJerk;
      solution.message = "min A's start, min T, did not converge (" + solution.message + ")";
    }
  }
  return pressureResult(problem, std::move(solution), options);
}

}  // namespace

ActuatedShiftSolveOptions pressureSolveOptions(const ShiftSolveOptions& o) {
  if (o.end != ShiftEnd::Steady) throw ShiftRequestError("end", "under pressure control a shift ends at its steady point");
  ActuatedShiftSolveOptions a;
  a.grid.inertia_intervals = o.intervals;
  if (o.substeps > 0) a.grid.substeps = o.substeps;
  a.print_level = o.ipopt.print_level;
  a.max_iterations = o.ipopt.max_iterations;
  a.stop_requested = o.ipopt.stop_requested;
  a.ipopt_options_file = o.ipopt.options_file;
  return a;
}

ShiftControl controlFor(const ShiftProblem& problem, ShiftControl asked) {
  return resolveControl(problem.powertrain().gearbox(), problem.shift(), asked);
}

ShiftResult solveShift(const ShiftProblem& problem, const ShiftRequest& request) {
  checkShiftRequest(request);
  if (controlFor(problem, request.control) == ShiftControl::Pressure) return solveUnderPressureControl(problem, request);
  return solveUnderTorqueControl(std::make_shared<const ShiftProblem>(problem), request);
}

ShiftFront solveFront(const ShiftProblem& shift, int points, const ShiftRequest& r) {
  if (points < 3 || points > 100) throw ShiftRequestError("points", "expected 3..100 front points");
  ShiftFront front;
  front.control = controlFor(shift, r.control);
  if (front.control == ShiftControl::Pressure) {
    const ActuatedShiftSolveOptions options = pressureSolveOptions(r.options);
    const auto problem = std::make_shared<const ActuatedShiftProblem>(shift);
    ActuatedTradeOffFront f = ActuatedShiftOptimizer(*problem, options).tradeOff(points, r.options.jerk_tolerance_relative, r.progress);
    for (ActuatedShiftSolution& s : f.points) front.points.push_back(pressureResult(problem, std::move(s), options));
    front.end_definition = f.end_definition;
    front.compromise = f.compromise;
    front.complete = !front.points.empty() && f.complete;
    front.problem = std::shared_ptr<const ShiftProblem>(problem, &problem->shiftProblem());
    front.pressure_problem = problem;
    return front;
  }
  const auto problem = std::make_shared<const ShiftProblem>(shift);
  TradeOffFront f = withSubstepsChecked([&] { return ShiftOptimizer(*problem, r.options).tradeOff(points, r.progress); });
  for (ShiftSolution& s : f.points) front.points.push_back(torqueResult(problem, std::move(s), r.options));
  front.min_time = torqueResult(problem, std::move(f.min_time), r.options);
  front.end_definition = f.end_definition;
  front.compromise = f.compromise;
  front.complete = f.complete;
  front.problem = problem;
  return front;
}

}  // namespace atshift
