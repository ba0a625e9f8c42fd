#pragma once
// The last rung before a verdict (issue 32): where min T of one shift does not converge from
// nothing, it is solved at an easier cell of the same shift, pedal and grade (another vehicle
// speed), and the solution is carried back to the asked cell in steps, each solve starting from
// the previous one moved onto the next cell's ends (continuationStart, ShiftOptimizer::minTimeFrom),
// as a map's chain does along its speeds (docs/model.md §20). Why: min T's ladder starts from
// guesses that know nothing of the shift; a neighbour's optimum knows its shape and duration.
// The hauler's 2-1 at 2.1675 km/h, pedal 1, failed from nothing after 10 attempts and 33 s, and
// the map's warm start from its neighbour at 3.47 km/h solved it (0.16581 s).
//
// The rule, bounded in cost:
//  - worthAContinuation: only a min T that failed as a method fails. Not a converged one, not an
//    `infeasible` (the verdict has its evidence: an end no gear holds, or a minimum-violation
//    optimum with a violation left), not one found not representable (the diagnosis's relaxed
//    optimum needs a slip to change sign), not an interrupted one (the user asked it to stop),
//    not one whose time budget ran out (more solves would spend more of what is spent).
//  - The easier cells: the asked speed times kSpeedFactors, in that order (faster first: a crawl,
//    with the converter near stall, is the hard end of a shift's speeds, docs/model.md §20), each solved from
//    nothing with min T's ladder; speeds at which the shift has no end points are skipped. The
//    first that converges is the start; only that one is marched from.
//  - The march: first the whole way in one step; where a step does not converge, the step is
//    halved (at most kMaxHalvings times, so the shortest step is 1/8 of the way) and retried from
//    the last converged cell; a step never grows again. Each step is one solve of at most
//    kStepIterations (the map's warm start: converging ones take tens of iterations). So at most
//    kSpeedFactors.size() ladders and 2^kMaxHalvings + kMaxHalvings solves of kStepIterations.
//  - ShiftSolveOptions::time_budget, where set, bounds the whole result: the failed min T, the
//    easier cells and the march together; each solve gets what is left. Where it runs out the
//    status is `time_limit`, and the message says where the continuation was.
//  - The result counts every solve (attempts, iterations, wall and CPU time), the failed min T's
//    included, and its message says how it was found ("from 18.75 km/h by continuation in 1 step
//    (min T from nothing: iteration_limit after 8 attempts)", the 4-5 at 15 km/h of the test),
//    or why the continuation found nothing.
// Not done: a lower pedal as the easier cell, and a march from the next candidate where the
// first one's fails (both would add ladders from nothing to a failing cell's cost).
#include <functional>
#include <vector>

#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/optimization/shift_problem.hpp"

namespace atshift {

/// Whether a min T that did not converge is one a continuation from a neighbour may still solve
/// (the rule above; the map's retries use it too).
bool worthAContinuation(const ShiftSolution& min_time);

/// The shift problem of the same shift, grade and pedal at another speed [km/h]; it may throw what
/// the ShiftProblem constructor throws (no end points there), and the speed is then skipped.
using ProblemAtSpeed = std::function<ShiftProblem(double speed_kmh)>;

struct ContinuationLadder {
  /// The easier cells' speeds as factors of the asked one, tried in this order.
  static constexpr double kSpeedFactors[] = {1.25, 1.5, 1.75, 2.0, 0.75};
  static constexpr int kMaxHalvings = 3;
  static constexpr int kStepIterations = 200;

  /// The march's next cell [km/h] from the last one reached, with the current step (signed,
  /// towards `to`): `to` itself where it lies within the step (the last step lands exactly on the
  /// asked speed), otherwise one step on.
  static double nextSpeed(double reached, double to, double step);

  /// min T of `problem` by continuation, where `failed` (its min T from nothing) did not converge
  /// and worthAContinuation(failed). Returns the converged solution of `problem`, or `failed`
  /// with every solve counted and the message saying what was tried; `at_speed` makes the other
  /// cells (default: the same shift, grade and pedal, and the settle horizon where it was given).
  /// `from_speed`, where given, is set to the easier cell's speed when the result was found so,
  /// NaN otherwise.
  static ShiftSolution solve(const ShiftProblem& problem, const ShiftSolveOptions& options, ShiftSolution failed,
                             const ProblemAtSpeed& at_speed = {}, double* from_speed = nullptr);
};

/// optimizer.minTime() (from nothing), and where that did not converge and is worth it, the
/// continuation ladder (ContinuationLadder::solve) on the optimizer's problem and options.
/// What `optimize` runs for min T.
ShiftSolution minTimeWithContinuation(ShiftOptimizer& optimizer, const ProblemAtSpeed& at_speed = {},
                                      double* from_speed = nullptr);

}  // namespace atshift
