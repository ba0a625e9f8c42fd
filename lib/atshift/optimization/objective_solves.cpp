#include "atshift/optimization/objective_solves.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace atshift {

ShiftSolution minJerkAt(ShiftSolver& solver, double duration, const ShiftSolution* warm, int max_iterations) {
  solver.settleMinJerkAfter(warm);
  const ocp::SolverResult* duals = warm && warm->objective == ShiftObjective::MinJerk ? &warm->solver : nullptr;
  const ShiftPosing posing = solver.posing();
  return solver.asResult([&] {
    return solver.solve(ShiftObjective::MinJerk, duration, posing, solver.startFrom(posing, warm, duration), duals,
                        solver.limits(max_iterations));
  });
}

ShiftSolution minTimeFromStart(ShiftSolver& solver, const ShiftSolution& start, int max_iterations) {
  ShiftPosing posing = solver.posing();
  posing.duration_upper = std::max(posing.duration_upper, kWarmStartReach * start.shiftDuration());
  return solver.asResult([&] {
    return solver.solve(ShiftObjective::MinTime, 0.0, posing, solver.startFrom(posing, &start, 0.0), nullptr,
                        solver.limits(max_iterations));
  });
}

ShiftSolution jerkBoundedMinTime(ShiftSolver& solver, double jerk_bound, const ShiftSolution& start, int max_iterations,
                                 double duration_upper) {
  if (!(jerk_bound > 0.0 && std::isfinite(jerk_bound)))
    throw std::invalid_argument("jerkBoundedMinTimeFrom: the jerk bound must be positive and finite");
  // With the sync end, the min-A solves after it (a front's points) settle over the settle
  // duration of the min T it starts from, as after min A from that min T.
  solver.settleMinJerkAfter(&start);
  ShiftPosing posing = solver.posing();
  posing.jerk_bound = jerk_bound;
  posing.duration_upper = duration_upper;
  return solver.asResult([&] {
    return solver.solve(ShiftObjective::JerkBoundedMinTime, 0.0, posing, solver.startFrom(posing, &start, 0.0), nullptr,
                        solver.limits(max_iterations));
  });
}

ShiftSolution jerkFloorFrom(ShiftSolver& solver, const ShiftSolution& shortest, double longest, int max_iterations) {
  const double T0 = shortest.shiftDuration();
  if (!(T0 > 0.0 && longest > T0)) throw std::invalid_argument("jerkFloor: the longest duration must exceed the shortest's");
  ShiftPosing posing = solver.posing();
  posing.duration_upper = longest;
  return solver.asResult([&] {
    return solver.solve(ShiftObjective::JerkFloor, T0, posing, solver.startFrom(posing, &shortest, std::min(2.0 * T0, longest)),
                        nullptr, solver.limits(max_iterations));
  });
}

ShiftSolution zeroJerkFrom(ShiftSolver& solver, const ShiftSolution* warm) {
  const ShiftPosing posing = solver.posing();
  ShiftSolver::Limits limits;
  limits.max_iterations = solver.options().zero_jerk_max_iterations;
  limits.max_seconds = solver.options().zero_jerk_max_seconds;
  return solver.asResult([&] {
    return solver.solve(ShiftObjective::ZeroJerk, 0.0, posing, solver.startFrom(posing, warm, 0.0), nullptr, limits);
  });
}

}  // namespace atshift
