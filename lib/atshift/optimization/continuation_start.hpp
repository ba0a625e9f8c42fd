#pragma once
// A start for one shift problem from the solution of a neighbouring one (issue 14's
// continuation over a map: the same shift, pedal and grade at the next vehicle speed). The
// neighbour's trajectory is moved onto the new problem's ends by a correction linear in time:
//
//   x(t_k) = x̂(t_k) + (1 − s_k)·(x_0 − x̂_0) + s_k·(x_T − x̂_T),   s_k = k/N,
//   u_k    = û_k    + (1 − s_k)·(u_0 − û_0) + s_k·(u_T − û_T),   s_k = (k + ½)/N,
//
// with x_0, x_T (u_0, u_T) the new problem's initial and final states (steady controls,
// ShiftProblem::initialState, finalState, initialControl, finalControl) and x̂_0, x̂_T (û_0, û_T)
// the neighbour's. The start then meets the new initial and final conditions exactly and keeps
// the neighbour's shape in between: its defects are the neighbour's plus the change of the
// dynamics with speed, which is small between neighbouring cells. The duration is the
// neighbour's. A settle phase (the sync end, or the steady end reached in two stages) is moved
// by the change of the target gear's end state, x_T mapped by ShiftProblem::targetState.
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/optimization/shift_problem.hpp"

namespace atshift {

/// `solution` (of `from`) moved onto `to`'s ends, as a warm start for ShiftOptimizer::minTime
/// of `to`. Only the grids are meaningful in the result. Throws std::invalid_argument when the
/// two problems' layouts differ (another shift or another set of slipping elements).
ShiftSolution continuationStart(const ShiftProblem& from, const ShiftSolution& solution, const ShiftProblem& to);

}  // namespace atshift
