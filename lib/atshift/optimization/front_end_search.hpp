#pragma once
// The end of the paper's front (its §3, docs/model.md §16): the shortest shift without jerk, the
// shortest duration whose min-jerk value is below a tolerance (a fraction of the min-T jerk).
//
//   0. in one solve: min T with ∫(da/dt)² dt <= tolerance (the ε-constraint form), from min T;
//      where a jerk floor lies above the tolerance (no duration brings the jerk below it) that is
//      infeasible, and the floor is found in one solve of min A with the duration free, the end
//      then min T bounded at the floor plus the tolerance
//   1. otherwise widen: min-jerk solves at durations growing from min T, each warm-started from
//      its nearest neighbour, until one is below the tolerance or min A levels off (a floor)
//   2. a floor: the lowest min A tried, refined by golden-section search
//   3. bisection between the longest shift above the level and the shortest at or below it
// With ShiftSolveOptions::zero_jerk_end, the paper's min t_f with a = 0 at the interior nodes is
// tried before step 2 (degenerate for a discretised shift). The definition used is reported.
// A floor's cause: a slipping element carries only a friction torque, and a steady-end shift has
// no torque phase; where an element's holding reaction at its end of the shift has the sign of a
// motor for its slip, its torque must jump there, and the jerk of that jump stays whatever the
// duration.

#include <functional>
#include <string>

#include "atshift/optimization/shift_solver.hpp"

namespace atshift {

/// Where the search looks first: at the tolerance (a jerk-bounded min T from min T), or at a jerk
/// floor (min A with the duration free), where a neighbouring problem's end lay at one.
enum class FrontEndFirst { AtTolerance, AtFloor };

/// The end of the front from `min_time` (a converged min T of `solver`'s problem), and how it was
/// defined in `definition`; `progress` is told each solve of the search. One result: its attempts
/// and totals are the search's own solves.
ShiftSolution endOfFrontFrom(ShiftSolver& solver, const ShiftSolution& min_time, std::string* definition,
                             const std::function<void(const std::string&)>& progress, FrontEndFirst first);

}  // namespace atshift
