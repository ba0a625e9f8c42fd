#pragma once
// The NLP of one solve of a shift (docs/model.md §17): the inertia phase alone with steady ends
// (one MultipleShooting of ShiftProblem::ocp), or the inertia and settle phases joined at
// synchronisation (one MultiPhaseShooting of ShiftProblem::syncEnded). What the solve poses
// beyond its objective and duration is a value, ShiftPosing, that each of the optimizer's
// strategies states for its own solves.

#include <memory>
#include <vector>

#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/shooting_layout.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/optimization/shift_solution.hpp"
#include "atshift/optimization/shift_solve_options.hpp"

namespace atshift {

/// How one solve poses the shift, beyond its objective and duration.
struct ShiftPosing {
  ShiftEnd end = ShiftEnd::Steady;
  /// The friction law alone instead of fixed slip directions (ShiftProblem::ocpWithFreeSlipDirections):
  /// min T's diagnosis only.
  bool free_slip_directions = false;
  /// A_max of ShiftObjective::JerkBoundedMinTime.
  double jerk_bound = ocp::kInfinity;
  /// The settle duration's weight in min T with the sync end: the tie-break, or 1 for the steady
  /// end reached in two stages (ShiftProblem::syncEnded).
  double settle_time_weight = ShiftProblem::kSettleTieBreak;
  /// The settle phase's fixed duration in min A with the sync end (0: the problem's horizon).
  double settle_for_min_jerk = 0.0;
  /// A free duration's upper bound: the problem's, or a feasible shift's that was longer.
  double duration_upper = 0.0;
};

/// One solve's NLP and its layout.
struct ShiftTranscription {
  std::unique_ptr<ocp::MultipleShooting> single;   ///< steady ends
  std::unique_ptr<ocp::MultiPhaseShooting> multi;  ///< inertia phase, then settle phase
  ocp::Nlp& nlp() { return single ? static_cast<ocp::Nlp&>(*single) : static_cast<ocp::Nlp&>(*multi); }
  /// The inertia phase; its variables come first in w either way.
  const ocp::MultipleShooting& inertia() const { return single ? *single : multi->phase(0); }
};

/// The transcription of `problem` (its end-fuel branch and load rows as it carries them) for
/// `objective` at `duration` (fixed-duration objectives), a free duration bounded by `longest`,
/// M = `substeps` in the inertia phase. The settle phase's M follows from the step rule up to
/// three settle horizons (a given options.substeps is kept); throws UnsafeStepError where a given
/// M cannot resolve a fixed settle phase.
ShiftTranscription transcribeShift(const ShiftProblem& problem, const ShiftSolveOptions& options,
                                   const ShiftPosing& posing, ShiftObjective objective, double duration, double longest,
                                   int substeps);

/// Where each variable of a solve posed with `end` sits in w: one phase of options.intervals, or
/// with the sync end that and the settle phase's options.settle_intervals. It depends on neither
/// M nor the objective, so that starts are packed without a transcription.
ocp::MultiPhaseLayout shiftLayout(const ShiftProblem& problem, const ShiftSolveOptions& options, ShiftEnd end);

/// The grids of a solution whose primal point is `w`, in a layout of shiftLayout.
void unpackShift(const ocp::MultiPhaseLayout& layout, const Eigen::VectorXd& w, ShiftSolution& solution);

}  // namespace atshift
