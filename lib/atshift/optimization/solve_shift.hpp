#pragma once
// The optimisation layer's one entry point (docs/library.md, "One shift, either control"): a
// shift problem and a request in, a ShiftResult (shift_result.hpp) out, under torque or
// pressure control as the gearbox and the request decide (shift_control.hpp).
//
//   solveShift(problem, request)          one objective:
//     MinTime    torque: min T by its ladder, then by continuation from an easier cell
//                (continuation_ladder.hpp); pressure: min T over fill, torque and inertia phases
//                from the torque-controlled min T (actuated_shift_optimizer.hpp)
//     MinJerk    min ∫(da/dt)² dt at request.duration, from min T where it converged
//     ZeroJerk   torque control only: the end of the front, the shortest shift without jerk
//                (front_end_search.hpp)
//   solveFront(problem, points, request)  the time/jerk trade-off front and its knee
//
// A request the shift cannot take (an objective, a duration, a control, an end, a given M that
// cannot resolve the duration) is refused before or during the solve with a ShiftRequestError
// naming the item; a solve that does not converge is a status in the result, never an exception.

#include <functional>
#include <string>

#include "atshift/optimization/shift_control.hpp"
#include "atshift/optimization/shift_request_error.hpp"
#include "atshift/optimization/shift_result.hpp"
#include "atshift/optimization/shift_solve_options.hpp"

namespace atshift {

struct ShiftRequest {
  /// MinTime, MinJerk or ZeroJerk (the internal objectives JerkBoundedMinTime and JerkFloor are
  /// steps of ZeroJerk's search, not requests).
  ShiftObjective objective = ShiftObjective::MinTime;
  double duration = 0.0;  ///< MinJerk: the whole shift's duration, in (0, kLongestDuration] [s]
  ShiftControl control = ShiftControl::Auto;
  /// The solves' settings; under pressure control its grid's inertia phase has `intervals`, its
  /// RK4 steps `substeps` (4 where 0), and Ipopt's print level, iteration limit, options file and
  /// stop request are the same (pressureSolveOptions).
  ShiftSolveOptions options;
  /// Told each solve of ZeroJerk's search and each point of a front, as a line.
  std::function<void(const std::string&)> progress;
  static constexpr double kLongestDuration = 10.0;
};

/// ShiftRequestError where the request asks for no shift: an objective other than the three, or
/// MinJerk without a duration in (0, kLongestDuration]. solveShift checks it first; a caller
/// checks it before building problems to refuse early.
void checkShiftRequest(const ShiftRequest& request);

/// The settings of a pressure-controlled solve made from `options`. ShiftRequestError (item "end")
/// for ShiftEnd::Sync: under pressure control a shift ends at its steady point.
ActuatedShiftSolveOptions pressureSolveOptions(const ShiftSolveOptions& options);

/// The control `problem`'s shift runs under for `asked` (resolveControl on its gearbox).
ShiftControl controlFor(const ShiftProblem& problem, ShiftControl asked);

/// `request` solved on `problem`. Throws ShiftRequestError for a request this shift cannot take,
/// and under pressure control what ActuatedShiftProblem's constructor throws (DomainError).
ShiftResult solveShift(const ShiftProblem& problem, const ShiftRequest& request);

/// The trade-off front of `problem` in `points` (3..100) points: min T, the end of the front (the
/// shortest shift whose jerk integral is at most options.jerk_tolerance_relative of min T's) and
/// min A at durations between; request.objective and request.duration are not used.
ShiftFront solveFront(const ShiftProblem& problem, int points, const ShiftRequest& request);

}  // namespace atshift
