#pragma once
// min T of a skip shift made in stages through an intermediate gear (staged_shift_problem.hpp,
// docs/model.md §17): min T_0 + T_1 over the two inertia phases g→i and i→h joined at the first
// stage's synchronisation, solved as one multi-phase NLP (multi_phase_shooting.hpp) with Ipopt.
//
//   start      each stage's linear guess (g's start to gear i's point over T_s,0, gear i's point
//              to h's end over T_s,1), which meets the junction exactly; a second attempt from it
//              without MUMPS's pivoting and with the monotone barrier, as min T's ladder does
//   RK4 steps  per stage by the step rule of shift_problem.hpp at the expected duration, then
//              again at the solution's (more or fewer steps), as ShiftOptimizer::solve does
//   result     a ShiftSolution of the whole shift g→h: every sample of both stages lifted into
//              g→h's coordinates (StagedShiftProblem::toWhole, wholeControl), the metrics from
//              the stages' own RK4 steps (the jerk integral, each element's dissipated energy),
//              the loads on the lifted samples, its `grid` the whole shift on N uniform intervals
//              (a start for a neighbouring cell's one-phase solve) and ShiftSolution::stages the
//              intermediate gear and the switch time
//   replay     each stage replayed by the simulator in its own dynamics (grid_replay.hpp), the
//              second from its first node (the switch state); the energy an element put in as a
//              motor summed over both, the node error the larger of the two
//   bounds     a stage duration on a bound of its own is reported at an artificial bound.

#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/optimization/staged_shift_problem.hpp"

namespace atshift {

/// min T of `problem` in `options.intervals` intervals per stage, within `max_cpu_seconds` of the
/// solving thread's CPU (0: no limit); the solution of the whole shift (see the header).
ShiftSolution minTimeInStages(const StagedShiftProblem& problem, const ShiftSolveOptions& options,
                              double max_cpu_seconds = 0.0);

}  // namespace atshift
