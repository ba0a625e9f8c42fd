#pragma once
// One result per objective, each one solve from a start (shift_solver.hpp), within one time
// budget and with its totals (ShiftSolver::asResult). The ladders that make min T and the end of
// the front robust (min_time_ladder.hpp, front_end_search.hpp) are built from these.
//
//   minJerkAt         min ∫(da/dt)² dt at t_f = T, warm-started from a min-jerk neighbour's duals
//   minTimeFromStart  min t_f from a start of another problem (continuation), the duration's
//                     upper bound admitting kWarmStartReach times the start's
//   jerkBoundedMinTime   min t_f s.t. ∫(da/dt)² dt <= A_max (the ε-constraint form of the paper's §3)
//   jerkFloorFrom     min ∫(da/dt)² dt with t_f free in [T_min, longest]
//   zeroJerkFrom      min t_f with a = 0 at the interior nodes (the paper's end of the front)

#include "atshift/optimization/shift_solver.hpp"

namespace atshift {

ShiftSolution minJerkAt(ShiftSolver& solver, double duration, const ShiftSolution* warm, int max_iterations);

/// The duration's upper bound admits kWarmStartReach times the start's duration: the bound comes
/// from the time scale estimated at the start point (ShiftProblem::durationUpper), which near
/// converter stall can lie far below the shift, while a neighbouring problem's duration is the
/// better scale. Cut to the bound, a continuation start fails, and its cell falls back to the
/// whole ladder from nothing. A solution on the bound is still reported as at an artificial bound.
ShiftSolution minTimeFromStart(ShiftSolver& solver, const ShiftSolution& start, int max_iterations);
constexpr double kWarmStartReach = 3.0;

/// `duration_upper`: a free duration's upper bound for this solve (the end search's reach).
ShiftSolution jerkBoundedMinTime(ShiftSolver& solver, double jerk_bound, const ShiftSolution& start, int max_iterations,
                                 double duration_upper);

/// From `shortest` (a min T) stretched to twice its duration (or `longest`).
ShiftSolution jerkFloorFrom(ShiftSolver& solver, const ShiftSolution& shortest, double longest, int max_iterations);

/// At most options.zero_jerk_max_iterations and zero_jerk_max_seconds: the problem is degenerate.
ShiftSolution zeroJerkFrom(ShiftSolver& solver, const ShiftSolution* warm);

}  // namespace atshift
