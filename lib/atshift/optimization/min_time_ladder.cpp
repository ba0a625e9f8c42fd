#include "atshift/optimization/min_time_ladder.hpp"

#include <optional>

#include "atshift/core/domain_error.hpp"
#include "atshift/core/format_number.hpp"
#include "atshift/optimization/infeasibility_verdict.hpp"
#include "atshift/optimization/min_time_diagnosis.hpp"
#include "atshift/optimization/objective_solves.hpp"
#include "atshift/optimization/staged_shift_solver.hpp"

namespace atshift {
namespace {

/// min T's fallback: min-jerk at durationUpper() × kHomotopyGrowth^k up to kHomotopyReach ×
/// durationUpper().
constexpr double kHomotopyGrowth = 3.0, kHomotopyReach = 3.0;
/// Each Ipopt run of the staged solve: a few hundred iterations suffice where the stages
/// converge, and the rest of the ladder keeps its budget where they do not.
constexpr int kStagedIterations = 1000;

/// The shift swaps two or more pairs and ends at the steady point: it may be made in stages.
bool stageable(const ShiftSolver& solver) {
  return solver.options().end == ShiftEnd::Steady && solver.problem().shift().off_going.size() >= 2;
}

ShiftSolution minTimeSolve(ShiftSolver& solver, const Eigen::VectorXd& start, const ShiftSolver::Limits& limits) {
  return solver.solve(ShiftObjective::MinTime, 0.0, solver.posing(), start, nullptr, limits);
}

ShiftSolver::Limits withoutPivoting(ShiftSolver::Limits limits, const std::string& mu_strategy = "") {
  limits.pivoting = false;
  limits.mu_strategy = mu_strategy;
  return limits;
}

/// In stages through the intermediate gears, best first (staged_shift_solver.hpp, within what is
/// left of the budget): the result where it converges or stops on an artificial bound; otherwise
/// nothing, and `why` says by name which elements one phase did not swap and what the stages did.
std::optional<ShiftSolution> inStages(ShiftSolver& solver, int& attempts, std::string& why) {
  const ShiftProblem& problem = solver.problem();
  const Gearbox& box = problem.powertrain().gearbox();
  const std::string swap = swappedElements(box, problem.shift());
  const std::string one_phase = solver.options().stages == StagePolicy::Always
                                    ? "the swap of " + swap + " made in stages (asked for)"
                                    : "one inertia phase did not swap " + swap + " at once from its first two starts";
  const std::vector<int> gears = intermediateGears(problem.powertrain(), problem.shift());
  if (gears.empty()) {
    why = one_phase + ", and no gear between the two shares the held elements with both to make it in stages";
    return std::nullopt;
  }
  ShiftSolveOptions options = solver.options();
  options.ipopt.max_iterations = std::min(options.ipopt.max_iterations, kStagedIterations);
  std::string tried;
  for (const int through : gears) {
    const double left = solver.budgetLeft();
    if (!(left > 0.0)) break;
    try {
      const StagedShiftProblem staged(problem, through);
      ShiftSolution s = minTimeInStages(staged, options, std::isfinite(left) ? left : 0.0);
      attempts += s.attempts;
      solver.spent().addSolves(s);
      if (usable(s)) {
        s.message = one_phase + "; " + s.message;
        return s;
      }
      tried += (tried.empty() ? "" : "; ") + ("in stages " + staged.label() + " it ended " + s.statusName() +
                                              (s.message.empty() ? "" : ": " + s.message));
      if (s.solver.status == ocp::SolveStatus::Interrupted) break;
    } catch (const DomainError& e) {  // gear i has no (quasi-)steady point at this speed, say
      tried += (tried.empty() ? "" : "; ") + ("through gear " + box.gears[through].name + " it cannot be made: " + e.detail());
    } catch (const LoadLimitBelowEnd& e) {  // gear i's own point breaks a load limit of the files
      tried += (tried.empty() ? "" : "; ") + ("through gear " + box.gears[through].name + " it cannot be made: " + e.what());
    }
  }
  why = one_phase + (tried.empty() ? ", and the budget left nothing for the stages" : ", and " + tried);
  return std::nullopt;
}

/// What a sync-ended solve is for: only a start (it leaves the end-fuel branch as it found it),
/// or the result (a usable one keeps the branch its end holds).
enum class SyncSolve { Start, Result };

/// min T with the sync end and this settle weight, from the primal point of `from` (a solution in
/// the sync end's layout) or, without one, from the sync end's linear guess, its free duration
/// bounded by `duration_upper`; an UnsafeStepError (a given --substeps too few for the settle
/// phase) is an InvalidProblem status.
ShiftSolution solveEndingAtSync(ShiftSolver& solver, double settle_time_weight, const ShiftSolution* from,
                                int max_iterations, SyncSolve kind, double duration_upper) {
  ShiftPosing posing = solver.posing();
  posing.end = ShiftEnd::Sync;
  posing.settle_time_weight = settle_time_weight;
  posing.duration_upper = duration_upper;
  const EndFuel branch = solver.findings().end_fuel;
  ShiftSolution s;
  try {
    const Eigen::VectorXd start = from ? from->solver.primal : solver.startFrom(posing, nullptr, 0.0);
    s = solver.solve(ShiftObjective::MinTime, 0.0, posing, start, nullptr, solver.limits(max_iterations));
  } catch (const UnsafeStepError& e) {
    s.solver.status = ocp::SolveStatus::InvalidProblem;
    s.message = e.what();
  }
  if (!(kind == SyncSolve::Result && usable(s))) solver.findings().end_fuel = branch;
  return s;
}

/// Where the one-phase form finds no shift even from the joined sync-ended one, the shift may
/// need an on-coming element to hold against its slip direction before the end, which only a
/// locked element can (docs/model.md §17). The sync end's two phases are such a shift; weighing
/// the settle phase's duration like the synchronisation time makes min T the time to the steady
/// point, the steady end's own objective. From the sync-ended min T's primal point (its
/// multipliers belong to the tie-break's objective). Throws std::invalid_argument when the end
/// leaves the engine free (a power-off pedal shift: no steady point to reach).
ShiftSolution solveInTwoStages(ShiftSolver& solver, const ShiftSolution& sync) {
  const ShiftProblem& problem = solver.problem();
  if (problem.engineEnd() == EngineEnd::Free)
    throw std::invalid_argument("minTimeInTwoStages: a power-off pedal shift ends with the engine free, at no steady point");
  // The lock may come later than the one-phase bound on the duration allows (that bound comes
  // from the time scale at the start): in two stages it is bounded as the settling is.
  const double upper = std::max(solver.findings().duration_upper, problem.settleUpper());
  ShiftSolution staged =
      solveEndingAtSync(solver, 1.0, &sync, solver.options().ipopt.max_iterations, SyncSolve::Result, upper);
  staged.in_two_stages = true;
  if (usable(staged)) {
    const std::string why = staged.message;
    staged.message = formatMessage("the steady end reached in two stages: every on-coming element locks at %.4g s, the target "
                                   "gear reaches its steady point at %.4g s",
                                   staged.sync_time, staged.settling_time) +
                     (why.empty() ? "" : "; " + why);
  }
  return staged;
}

/// min T's rung after the homotopy with the steady end (see the header): the sync end from the
/// linear guess, then min T from its two phases joined, then the steady end in two stages, then
/// the diagnosis from the joined shift. Nothing where the sync-ended min T does not converge.
std::optional<ShiftSolution> fromSyncEnded(ShiftSolver& solver, int& attempts) {
  // The sync end asks less of the inertia phase (its slips zero at T_0, the settling after it to
  // the locked gear with only the fuel to steer), and it converges from the linear guess where
  // the steady end does not. Its two phases joined end where the steady end does, every slip on
  // its side: a start from which min T only has to shorten the settling. It is not always a shift
  // of this form: after synchronisation an on-coming element holds with whatever reaction the
  // gear needs, which may be against its slip direction, while here its torque keeps its
  // friction direction at zero slip too. Such a shift is the steady end in two stages, tried
  // next; under the friction law alone (the diagnosis) it is a shift too.
  const ShiftProblem& problem = solver.problem();
  const ShiftSolveOptions& options = solver.options();
  ++attempts;
  const ShiftSolution sync =
      solveEndingAtSync(solver, ShiftProblem::kSettleTieBreak, nullptr, std::min(options.ipopt.max_iterations, kFirstAttemptIterations),
                        SyncSolve::Start, solver.findings().duration_upper);
  // (A sync end on an artificial bound is no start, and no result of this steady-ended min T.)
  if (!sync.converged() || solver.outOfBudget()) return std::nullopt;
  const ocp::GridTrajectory joined = problem.joinedAtSynchronisation(sync.grid, sync.settle_grid, options.intervals);
  // As the homotopy, the one-phase form only at affordable durations. The bound admits the
  // joined shift's duration while min T starts from it, and keeps it only if min T converges.
  std::optional<ShiftSolution> one_phase;
  Eigen::VectorXd start;
  if (solver.affordable(joined.t_final)) {
    double& upper = solver.findings().duration_upper;
    const double before = upper;
    upper = std::max(upper, joined.t_final * (1.0 + 1e-9));
    start = solver.pack(ShiftEnd::Steady, joined, nullptr);
    ++attempts;
    const EndFuel branch = solver.findings().end_fuel;
    one_phase = minTimeSolve(solver, start, solver.limits(options.ipopt.max_iterations));
    if (!one_phase->converged()) upper = before;
    if (usable(*one_phase) || one_phase->solver.status == ocp::SolveStatus::Interrupted || solver.outOfBudget())
      return one_phase;
    solver.findings().end_fuel = branch;  // a failed solve keeps nothing of what it tried
  }
  if (problem.engineEnd() != EngineEnd::Free) {
    ++attempts;
    ShiftSolution staged = solveInTwoStages(solver, sync);
    if (usable(staged)) {
      staged.message += " (no shift of the one-phase form, whose on-coming torques keep their friction directions to the "
                        "end, was found up to this attempt)";
      return staged;
    }
    if (solver.outOfBudget() || !one_phase) return one_phase;
  }
  if (!one_phase) return std::nullopt;
  diagnoseSlipDirections(solver, *one_phase, attempts, start);
  if (one_phase->not_representable)
    one_phase->message += formatMessage(
        "; with --end sync (the on-coming elements lock at synchronisation) it synchronises at %.4g s", sync.duration);
  return one_phase;
}

/// The homotopy (rung 3): a long shift is an easy problem (the slips have time to close, the
/// friction directions hold with room to spare), and its smoothest solution is a feasible start
/// from which min T only has to shorten the shift. It also tests the duration's upper bound, an
/// estimate of the time scale: where the shortest shift is longer (a converter near stall must
/// first recover the vehicle speed lost), a feasible min-jerk shift longer than the bound moves
/// the bound to its duration. A given M resolves the fastest mode up to a duration; the homotopy
/// stays below it. The min T from the first smooth shift, or nothing.
std::optional<ShiftSolution> homotopy(ShiftSolver& solver, int& attempts) {
  const ShiftProblem& problem = solver.problem();
  const double resolved = solver.longestForGivenSubsteps() * (1.0 - 1e-9);
  for (double d = problem.durationUpper(); d <= kHomotopyReach * problem.durationUpper() * (1.0 + 1e-12);
       d *= kHomotopyGrowth) {
    const double trial = std::min(d, resolved);
    if (!solver.affordable(trial) || solver.outOfBudget()) break;
    ++attempts;
    const ShiftSolution smooth = minJerkAt(solver, trial, nullptr, kFirstAttemptIterations);
    if (!smooth.converged()) {
      if (trial < d) break;
      continue;
    }
    solver.findings().duration_upper = std::max(problem.durationUpper(), trial);
    ++attempts;
    return minTimeSolve(solver, solver.startFrom(solver.posing(), &smooth, 0.0),
                        solver.limits(solver.options().ipopt.max_iterations));
  }
  return std::nullopt;
}

/// The restarts (rung 5), then the diagnosis and the verdict (rung 6); `s` is the last failure.
/// `unstaged`: why the stages did not help, said with a failure before the budget's sentence.
void restartsAndVerdict(ShiftSolver& solver, ShiftSolution& s, int& attempts, const Eigen::VectorXd& last_iterate,
                        const std::string& unstaged) {
  const ShiftSolveOptions& options = solver.options();
  const double T = solver.guessDuration(solver.options().end);
  const ShiftSolver::Limits limits = solver.limits(options.ipopt.max_iterations);
  const std::vector<std::pair<Eigen::VectorXd, std::string>> ladder{{solver.linearStart(T), "monotone"},
                                                                    {last_iterate, ""},
                                                                    {solver.linearStart(0.5 * T), ""},
                                                                    {solver.linearStart(2.0 * T), ""}};
  bool cut_short = false;  // the budget stopped the ladder before its end
  for (const auto& [start, mu] : ladder) {
    if (solver.outOfBudget()) {
      cut_short = true;
      break;
    }
    ++attempts;
    s = minTimeSolve(solver, start, withoutPivoting(limits, mu));
    if (s.converged()) break;
  }
  const bool steady = options.end == ShiftEnd::Steady;
  if (!s.converged() && s.solver.status != ocp::SolveStatus::Interrupted && steady && !solver.outOfBudget())
    diagnoseSlipDirections(solver, s, attempts, solver.linearStart(solver.guessDuration(solver.options().end)));
  if (s.solver.status == ocp::SolveStatus::LocalInfeasibility && !s.not_representable && steady && !solver.outOfBudget())
    judgeLocalInfeasibility(solver, s, attempts);
  if (!s.converged() && !unstaged.empty()) s.message += (s.message.empty() ? "" : "; ") + unstaged;
  if (!s.converged() && solver.outOfBudget() && (cut_short || s.solver.status == ocp::SolveStatus::MaximumTime)) {
    s.solver.status = ocp::SolveStatus::MaximumTime;
    // One sentence, with the count (an attempt that found the budget spent said only that).
    const bool said = s.message == solver.budgetSpent();
    s.message = solver.budgetSpent() + formatMessage(" after %.0f attempt", attempts) + (attempts == 1 ? "" : "s") +
                (s.message.empty() || said ? "" : "; " + s.message);
  }
}

/// min T's ladder from the one-phase form's starts (the header's rungs 1 and 3 to 6, and 2 under
/// StagePolicy::Auto).
ShiftSolution minTimeFromOnePhase(ShiftSolver& solver, const ShiftSolution* warm) {
  const ShiftSolveOptions& options = solver.options();
  const int limit = options.ipopt.max_iterations;
  const ShiftPosing posing = solver.posing();
  ShiftSolution s = minTimeSolve(solver, solver.startFrom(posing, warm, 0.0),
                                 solver.limits(warm ? limit : std::min(limit, kFirstAttemptIterations)));
  if (usable(s) || warm) return s;
  int attempts = 1;
  const Eigen::VectorXd last_iterate = s.solver.primal;
  // The second attempt, from the same start, factors the KKT systems without numerical
  // pivoting, and so do the restarts. Where the first failed, its multipliers typically
  // diverged, and MUMPS's threshold pivoting then delays so many pivots that its workspace is
  // reallocated again and again and one iteration takes seconds to minutes. Not for every solve:
  // the first attempt and the homotopy keep the pivoting, with which some solves converge that
  // do not without it.
  ++attempts;
  s = minTimeSolve(solver, solver.linearStart(solver.guessDuration(solver.options().end)),
                   withoutPivoting(solver.limits(std::min(limit, kFirstAttemptIterations))));
  if (usable(s)) {
    s.attempts = attempts;
    return s;
  }
  // A shift that swaps two or more element pairs at once, which the one-phase form has not made
  // from its first starts: in stages through an intermediate gear, as a controller makes it.
  // Before the homotopy and the restarts, whose further attempts at the one phase cost the most
  // and find it rarely.
  std::string unstaged;  // why one phase failed and the stages did not help, by the elements' names
  if (options.stages == StagePolicy::Auto && stageable(solver) && !solver.outOfBudget()) {
    std::optional<ShiftSolution> staged = inStages(solver, attempts, unstaged);
    if (staged) {
      staged->attempts = attempts;
      return std::move(*staged);
    }
  }
  if (std::optional<ShiftSolution> from_smooth = homotopy(solver, attempts)) {
    if (usable(*from_smooth)) {
      from_smooth->attempts = attempts;
      return std::move(*from_smooth);
    }
    s = std::move(*from_smooth);
  }
  // With the steady end, next from the shift ended at synchronisation, and where that fails too,
  // the diagnosis from it. After the homotopy: placed before it, it cost shifts that the second
  // attempt solves their budget.
  if (options.end == ShiftEnd::Steady && !solver.outOfBudget()) {
    std::optional<ShiftSolution> joined = fromSyncEnded(solver, attempts);
    if (joined && (usable(*joined) || joined->not_representable)) {
      joined->attempts = attempts;
      return std::move(*joined);
    }
  }
  restartsAndVerdict(solver, s, attempts, last_iterate, unstaged);
  s.attempts = attempts;
  return s;
}

}  // namespace

ShiftSolution minTimeLadder(ShiftSolver& solver, const ShiftSolution* warm) {
  return solver.asResult([&] {
    const ShiftProblem& problem = solver.problem();
    // An end no gear holds is infeasible for any duration: said at once, with the element and the
    // torque (infeasibility_verdict.hpp), instead of after the ladder's every attempt.
    if (const std::string why = endsBeyondCapacity(problem); !why.empty() && !warm) {
      const double T = solver.guessDuration(solver.options().end);
      ShiftSolution s = solver.unsolved(ShiftObjective::MinTime, solver.options().end, solver.substepsFor(T),
                                        solver.startFrom(solver.posing(), nullptr, 0.0), ocp::SolveStatus::Infeasible,
                                        "infeasible: " + why);
      s.attempts = 0;
      return s;
    }
    if (solver.options().stages == StagePolicy::Always && stageable(solver) && !warm) {
      int attempts = 0;
      std::string why;
      if (std::optional<ShiftSolution> staged = inStages(solver, attempts, why)) {
        staged->attempts = attempts;
        return std::move(*staged);
      }
      // What the stages did is said with the one-phase result below, whatever it is.
      ShiftSolution s = minTimeFromOnePhase(solver, warm);
      s.message += (s.message.empty() ? "" : "; ") + why;
      s.attempts += attempts;
      return s;
    }
    return minTimeFromOnePhase(solver, warm);
  });
}

ShiftSolution minTimeInTwoStagesFrom(ShiftSolver& solver, const ShiftSolution& sync_ended) {
  const ShiftSolveOptions& options = solver.options();
  if (options.end != ShiftEnd::Steady)
    throw std::invalid_argument("minTimeInTwoStages: the two stages reach the steady end; this optimizer ends at synchronisation");
  if (!(sync_ended.converged() && sync_ended.objective == ShiftObjective::MinTime) ||
      sync_ended.settle_grid.U.cols() != options.settle_intervals || sync_ended.grid.U.cols() != options.intervals)
    throw std::invalid_argument("minTimeInTwoStages: the start is not a converged sync-ended min T on this optimizer's grids");
  return solver.asResult([&] { return solveInTwoStages(solver, sync_ended); });
}

}  // namespace atshift
