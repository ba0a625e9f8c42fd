#pragma once
// min T made robust (docs/model.md §17): a ladder of starts and forms, each rung tried where the
// ones before it found no shift, the first usable result returned.
//
//   1. from `warm` when given (one solve); otherwise from the linear guess (at most
//      kFirstAttemptIterations), then from it again without MUMPS's numerical pivoting
//   2. a shift that swaps two or more element pairs: in stages through an intermediate gear
//      (staged_shift_solver.hpp; StagePolicy::Auto here, Always before step 1, Never not at all)
//   3. a homotopy: min-jerk at durationUpper() × kHomotopyGrowth^k up to kHomotopyReach times it,
//      the first that converges the start of min T, its duration the new upper bound
//   4. steady end: from the shift ended at synchronisation, its two phases joined; where the
//      one-phase form fails from it, the steady end in two stages (every on-coming element locks
//      at synchronisation)
//   5. restarts: the monotone barrier strategy, the first attempt's last iterate, linear guesses
//      of half and twice the guess duration, all without pivoting
//   6. where none converges (steady end): the shift with its slip directions free
//      (min_time_diagnosis.hpp): a slip that changes sign makes the result not representable; a
//      local infeasibility is judged by the minimum-violation problem (Infeasible, with the
//      violations named, or no verdict)
// An attempt whose multipliers diverge is abandoned (IpoptOptions::diverging_dual_infeasibility);
// the time budget (ShiftSolveOptions::time_budget) stops the ladder between attempts.

#include "atshift/optimization/shift_solver.hpp"

namespace atshift {

/// min T from `warm` (one solve) or by the ladder above, as one result.
ShiftSolution minTimeLadder(ShiftSolver& solver, const ShiftSolution* warm);

/// min T of the steady end in two stages (ShiftSolution::in_two_stages) from `sync_ended`, a
/// converged sync-ended min T on the solver's grids, as one result. Throws std::invalid_argument
/// when the solver ends at synchronisation, when a power-off pedal shift's engine is free at the
/// end (no steady point), or when the start is not such a min T.
ShiftSolution minTimeInTwoStagesFrom(ShiftSolver& solver, const ShiftSolution& sync_ended);

/// From nothing, min T's first attempt gets at most this many iterations: the solves that
/// converge from the linear guess take tens to hundreds, and one that has not by then is better
/// restarted than continued (MUMPS's workspace only grows, and a failing solve's iterations
/// become many times dearer).
constexpr int kFirstAttemptIterations = 400;

}  // namespace atshift
