#include "atshift/optimization/shift_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "atshift/core/format_number.hpp"
#include "atshift/optimization/infeasibility_verdict.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/optimization/shift_metrics.hpp"
#include "atshift/ocp/grid_resampling.hpp"

namespace atshift {

ShiftSolver::ShiftSolver(const ShiftProblem& problem, ShiftSolveOptions options)
    : problem_(problem), options_(std::move(options)) {
  findings_.duration_upper = problem_.durationUpper();
  findings_.end_fuel = problem_.endFuelBranch();
}

ShiftSolver::Limits ShiftSolver::limits(int max_iterations) const {
  Limits l;
  l.max_iterations = std::min(max_iterations, options_.ipopt.max_iterations);
  return l;
}

ShiftPosing ShiftSolver::posing() const {
  ShiftPosing p;
  p.end = options_.end;
  p.settle_for_min_jerk = findings_.settle_for_min_jerk;
  p.duration_upper = findings_.duration_upper;
  return p;
}

void ShiftSolver::settleMinJerkAfter(const ShiftSolution* start) {
  if (problem_.settleHorizonGiven()) findings_.settle_for_min_jerk = problem_.settleHorizon();
  else if (options_.end == ShiftEnd::Sync && start && start->objective == ShiftObjective::MinTime &&
           start->settle_grid.U.cols() > 0)
    findings_.settle_for_min_jerk = start->settle_grid.t_final;
}

void ShiftSolver::Spent::addRun(const ocp::SolverResult& run) {
  ++runs;
  iterations += run.iterations;
  seconds += run.cpu_time;
  wall_seconds += run.wall_time;
}

void ShiftSolver::Spent::addSolves(const ShiftSolution& s) {
  solves += s.attempts;
  runs += s.attempts;
  iterations += s.total_iterations;
  seconds += s.total_cpu_time;
  wall_seconds += s.total_solve_time;
}

double ShiftSolver::budgetLeft() const {
  return budget_end_ >= 0.0 ? budget_end_ - spent_.seconds : std::numeric_limits<double>::infinity();
}

std::string ShiftSolver::budgetSpent() const {
  return formatMessage("the time budget of %.4g s for this result ran out", options_.time_budget);
}

Eigen::VectorXd ShiftSolver::pack(ShiftEnd end, const ocp::GridTrajectory& inertia,
                                  const ocp::GridTrajectory* settle) const {
  const ocp::MultiPhaseLayout layout = shiftLayout(problem_, options_, end);
  if (layout.phaseCount() == 1) return layout.pack({inertia});
  const int N1 = options_.settle_intervals;
  const bool given = settle && settle->U.cols() > 0;
  ocp::GridTrajectory second = given ? *settle : problem_.settleGuess(N1);
  if (second.U.cols() != N1) second = ocp::resampleGrid(second, N1);
  if (!given) second.t_final = problem_.settleHorizon();
  return layout.pack({inertia, second});
}

double ShiftSolver::guessDuration(ShiftEnd end) const {
  return end == ShiftEnd::Sync ? 3.0 * std::min(problem_.syncScale(), problem_.timeScale()) : problem_.timeScale();
}

Eigen::VectorXd ShiftSolver::startFrom(const ShiftPosing& posing, const ShiftSolution* warm, double duration) const {
  if (warm && warm->in_two_stages && posing.end == ShiftEnd::Steady) {
    ocp::GridTrajectory joined = problem_.joinedAtSynchronisation(warm->grid, warm->settle_grid, options_.intervals);
    if (duration > 0.0) joined.t_final = duration;
    return pack(posing.end, joined, nullptr);
  }
  ocp::GridTrajectory guess = warm ? warm->grid : problem_.linearGuess(options_.intervals, guessDuration(posing.end));
  if (guess.U.cols() != options_.intervals) guess = ocp::resampleGrid(guess, options_.intervals);
  if (duration > 0.0) guess.t_final = duration;
  return pack(posing.end, guess, warm ? &warm->settle_grid : nullptr);
}

Eigen::VectorXd ShiftSolver::linearStart(double duration) const {
  return pack(options_.end, problem_.linearGuess(options_.intervals, duration), nullptr);
}

ShiftSolution ShiftSolver::unsolved(ShiftObjective objective, ShiftEnd end, int substeps, const Eigen::VectorXd& w0,
                                    ocp::SolveStatus status, std::string message) const {
  ShiftSolution solution;
  solution.objective = objective;
  solution.substeps = substeps;
  solution.solver.status = status;
  solution.solver.primal = w0;
  solution.message = std::move(message);
  unpackShift(shiftLayout(problem_, options_, end), w0, solution);
  return solution;
}

std::string ShiftSolver::endFuelProblem(const ShiftSolution& s, EndFuel branch) const {
  const std::optional<Eigen::VectorXd> end = endStateInTargetGear(problem_, s);
  return end ? problem_.withEndFuelBranch(branch).endFuelProblem(*end) : "";
}

ShiftSolution ShiftSolver::solveOnce(ShiftObjective objective, double duration, int substeps, const ShiftPosing& posing,
                                     EndFuel branch, const Eigen::VectorXd& w0, const ocp::SolverResult* warm,
                                     const Limits& limits) {
  const ShiftProblem posed = problem_.withEndFuelBranch(branch);
  const Powertrain& pt = problem_.powertrain();
  if (!hasLoadLimits(pt)) return solveTranscribed(posed, objective, duration, substeps, posing, w0, warm, limits);
  // The load limits imposed lazily: first without their rows (many shifts keep every limit with
  // room, and the rows cost iterations and time); where that solution breaks limits at points
  // where their rows would be imposed, again from it with the rows of those limits, until none
  // is broken.
  std::vector<char> mask(static_cast<std::size_t>(1 + pt.gearbox().numGearsets()), 0);
  ShiftSolution s = solveTranscribed(posed.withLoadRows(mask), objective, duration, substeps, posing, w0, warm, limits);
  for (std::size_t round = 0; round < mask.size(); ++round) {
    // A solve that failed with fewer rows fails with more too (rows only take shifts away).
    if (!s.converged() && s.solver.status != ocp::SolveStatus::AtArtificialBound) return s;
    std::string first;
    const std::vector<int> broken = loadLimitsBroken(posed, s, objective, duration, substeps, posing, &first);
    if (broken.empty()) return s;
    for (int id : broken) mask[static_cast<std::size_t>(id)] = 1;
    ShiftSolution with = solveTranscribed(posed.withLoadRows(mask), objective, duration, substeps, posing,
                                          s.solver.primal, nullptr, limits);
    if (!with.converged() && with.message.empty())
      with.message = "with fewer load rows the solution breaks " + first + "; with its rows it did not converge";
    s = std::move(with);
  }
  return s;
}

std::vector<int> ShiftSolver::loadLimitsBroken(const ShiftProblem& posed, const ShiftSolution& solution,
                                               ShiftObjective objective, double duration, int substeps,
                                               const ShiftPosing& posing, std::string* first) const {
  // Every row for the check (the posed problem without a mask).
  ShiftTranscription transcription = transcribeShift(posed.withLoadRows({}), options_, posing, objective, duration,
                                                     std::min(posing.duration_upper, longestForGivenSubsteps()), substeps);
  std::vector<int> broken;
  ocp::Nlp& nlp = transcription.nlp();
  if (solution.solver.primal.size() != nlp.numVariables()) return broken;
  Eigen::VectorXd g(nlp.numConstraints()), gl(nlp.numConstraints()), gu(nlp.numConstraints());
  Eigen::VectorXd wl(nlp.numVariables()), wu(nlp.numVariables());
  nlp.bounds(wl, wu, gl, gu);
  nlp.constraints(solution.solver.primal, g);
  // Per phase: its rows' and variables' offsets, its transcription, and its stage function's model.
  struct Phase {
    int rows, variables;
    const ocp::MultipleShooting* shooting;
    const PowertrainDynamics* model;
  };
  std::vector<Phase> phases;
  if (transcription.single) {
    phases.push_back({0, 0, transcription.single.get(), &problem_.model()});
  } else {
    const ocp::MultiPhaseShooting& multi = *transcription.multi;
    phases.push_back({multi.constraintOffset(0), multi.variableOffset(0), &multi.phase(0), &problem_.model()});
    phases.push_back({multi.constraintOffset(1), multi.variableOffset(1), &multi.phase(1), &problem_.targetModel()});
  }
  for (const Phase& phase : phases) {
    const int nx = phase.model->nx();
    std::vector<std::pair<int, int>> loads;  // (output index, limit id)
    for (const ocp::OutputBound& b : loadLimits(*phase.model, nx))
      loads.emplace_back(b.index, ShiftProblem::loadLimitId(*phase.model, nx, b));
    const double t_final = solution.solver.primal[phase.variables + phase.shooting->timeIndex()];
    for (int row = 0; row < phase.shooting->numConstraints(); ++row) {
      const ocp::MultipleShooting::Meaning m = phase.shooting->constraintMeaning(row);
      if (m.kind != ocp::MultipleShooting::Meaning::Path) continue;
      const auto load = std::find_if(loads.begin(), loads.end(), [&](const auto& l) { return l.first == m.entry; });
      if (load == loads.end()) continue;
      const int i = phase.rows + row;
      const double limit = std::max(std::abs(gl[i]), std::abs(gu[i]));
      if (!(g[i] > gu[i] + kLoadRowTolerance * limit || g[i] < gl[i] - kLoadRowTolerance * limit)) continue;
      if (std::find(broken.begin(), broken.end(), load->second) != broken.end()) continue;
      if (broken.empty() && first)
        *first = shiftOutputName(*phase.model, m.entry) +
                 formatMessage(" %.6g at t = %.4g s (its limit %.6g)", g[i], m.time_fraction * t_final, limit);
      broken.push_back(load->second);
    }
  }
  return broken;
}

ShiftSolution ShiftSolver::solveTranscribed(const ShiftProblem& posed, ShiftObjective objective, double duration,
                                            int substeps, const ShiftPosing& posing, const Eigen::VectorXd& w0,
                                            const ocp::SolverResult* warm, const Limits& limits) {
  const double longest = std::min(posing.duration_upper, longestForGivenSubsteps());
  ShiftTranscription transcription = transcribeShift(posed, options_, posing, objective, duration, longest, substeps);
  ocp::Nlp& nlp = transcription.nlp();
  ocp::IpoptOptions ipopt = options_.ipopt;
  ipopt.max_iterations = std::min(ipopt.max_iterations, limits.max_iterations);
  ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, limits.max_seconds);
  if (!limits.mu_strategy.empty()) ipopt.mu_strategy = limits.mu_strategy;
  if (!limits.pivoting) ipopt.mumps_pivot_tolerance = 0.0;
  const bool same_structure = warm && warm->constraint_multipliers.size() == nlp.numConstraints();
  ipopt.warm_start = same_structure;
  const double left = budgetLeft();
  if (!(left > 0.0)) return unsolved(objective, posing.end, substeps, w0, ocp::SolveStatus::MaximumTime, budgetSpent());
  ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, left);
  // A stop was asked for (Ctrl-C): every further solve of a sweep or front ends at once.
  if (ipopt.stop_requested && ipopt.stop_requested())
    return unsolved(objective, posing.end, substeps, w0, ocp::SolveStatus::Interrupted, "");
  ShiftSolution solution;
  solution.objective = objective;
  solution.substeps = substeps;
  solution.solver = ocp::solveWithIpopt(nlp, w0, ipopt, same_structure ? warm : nullptr);
  spent_.addRun(solution.solver);
  if (transcription.single) {
    solution.grid = transcription.single->unpack(solution.solver.primal);
  } else {
    unpackShift(transcription.multi->layout(), solution.solver.primal, solution);
    solution.settle_substeps = transcription.multi->phase(1).substeps();
  }
  evaluateShift(problem_, solution, transcription);
  reportArtificialBounds(solution, transcription, substeps, posing);
  return solution;
}

void ShiftSolver::reportArtificialBounds(ShiftSolution& solution, const ShiftTranscription& transcription, int substeps,
                                         const ShiftPosing& posing) const {
  const int N = options_.intervals;
  // A given M caps a free duration where its step would stop resolving the fastest mode.
  const double safe = problem_.largestSafeStep(problem_.longestResolvedDuration(N * substeps));
  const ocp::OcpProblem& p = transcription.inertia().problem();
  if (!solution.converged() && p.freeFinalTime() && p.t_final_upper < posing.duration_upper) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "the duration was capped at %.4g s so that %d RK4 steps per interval resolve the fastest mode "
                  "(%.4g 1/s, largest safe step %.4g s); more substeps may make the shift feasible",
                  p.t_final_upper, substeps, problem_.fastestMode(), safe);
    solution.message = text;
  }
  if (solution.converged() && p.freeFinalTime()) {
    // A duration on one of its bounds is the bound's answer, not the shift's.
    const double t = solution.duration, tolerance = 1e-6;
    const bool low = t <= p.t_final_lower * (1.0 + tolerance), high = t >= p.t_final_upper * (1.0 - tolerance);
    if (low || high) {
      char text[300];
      if (low)
        std::snprintf(text, sizeof text, "the duration %.6g s sits on its lower bound (the time scale %.4g s / %g)", t,
                      problem_.timeScale(), ShiftProblem::kDurationRange);
      else if (p.t_final_upper < posing.duration_upper)
        std::snprintf(text, sizeof text,
                      "the duration %.6g s sits on the longest that %d RK4 steps per interval resolve (largest safe step "
                      "%.4g s for the fastest mode, %.4g 1/s): more substeps needed",
                      t, substeps, safe, problem_.fastestMode());
      else if (p.t_final_upper > problem_.durationUpper())
        std::snprintf(text, sizeof text,
                      "the duration %.6g s sits on its upper bound %.4g s (widened past the time scale's %.4g s to admit "
                      "a longer feasible shift or start)",
                      t, p.t_final_upper, problem_.durationUpper());
      else
        std::snprintf(text, sizeof text, "the duration %.6g s sits on its upper bound (the time scale %.4g s x %g)", t,
                      problem_.timeScale(), ShiftProblem::kDurationRange);
      solution.solver.status = ocp::SolveStatus::AtArtificialBound;
      solution.message = text;
    }
  }
  if (solution.converged() && transcription.multi && transcription.multi->phase(1).problem().freeFinalTime()) {
    const ocp::OcpProblem& q = transcription.multi->phase(1).problem();
    const double t = solution.settle_grid.t_final, tolerance = 1e-6;
    if (t <= q.t_final_lower * (1.0 + tolerance) || t >= q.t_final_upper * (1.0 - tolerance)) {
      char text[200];
      std::snprintf(text, sizeof text, "the settle phase's duration %.6g s sits on a bound of [%.4g, %.4g] s", t,
                    q.t_final_lower, q.t_final_upper);
      solution.solver.status = ocp::SolveStatus::AtArtificialBound;
      solution.message = text;
    }
  }
}

ShiftSolution ShiftSolver::solve(ShiftObjective objective, double duration, const ShiftPosing& posing,
                                 const Eigen::VectorXd& w0, const ocp::SolverResult* warm, const Limits& limits) {
  const int N = options_.intervals;
  const bool fixed = objective == ShiftObjective::MinJerk;
  // One attempt however many times Ipopt runs below (the M rounds, the fuel branch), and none
  // where it never ran (a budget already spent, a stop asked for).
  const int runs_before = spent_.runs;
  // w0's own duration (the inertia phase's variables come first in w either way).
  const double expected =
      fixed ? duration : w0[ocp::MultipleShooting::timeIndexOf(problem_.model().nx(), problem_.model().nu())];
  const int M = substepsFor(expected);
  const double safe = problem_.largestSafeStep(expected);
  if (fixed && duration / (N * M) > safe * (1.0 + 1e-12)) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "RK4 step %.4g s (duration %.4g s / (%d intervals x %d substeps)) exceeds the largest safe step %.4g s "
                  "for the fastest mode of the shift (%.4g 1/s): use at least %d substeps",
                  duration / (N * M), duration, N, M, safe, problem_.fastestMode(),
                  static_cast<int>(std::ceil(duration / (N * safe))));
    throw UnsafeStepError(text);
  }
  EndFuel& branch = findings_.end_fuel;
  ShiftSolution s = solveOnce(objective, duration, M, posing, branch, w0, warm, limits);
  // A pedal shift's end holds the fuel branch chosen at the reference end (quasi_steady_end.hpp);
  // the free end speed can take it onto the other one: solve again on that branch from here, and
  // keep that branch for the solves after it where the solution holds it.
  if (s.converged() && problem_.pedal() && !endFuelProblem(s, branch).empty()) {
    const EndFuel other_branch = branch == EndFuel::Demand ? EndFuel::FullLoad : EndFuel::Demand;
    ShiftSolution other = solveOnce(objective, duration, M, posing, other_branch, s.solver.primal, nullptr, limits);
    const std::string problem =
        other.converged() ? endFuelProblem(other, other_branch) : "it did not converge on the other branch";
    if (other.converged() && problem.empty()) {
      s = std::move(other);
      branch = other_branch;
    } else {
      s.message = endFuelProblem(s, branch) + "; " + problem;
      s.solver.status = ocp::SolveStatus::NumericalFailure;
    }
  }
  // With M chosen here from the duration expected, the solution's own duration decides: a
  // longer one may need more steps (solve again from the solution until the step resolves the
  // fastest mode), a shorter one fewer (solve again with them, and keep the converged solution
  // if that re-solve fails). A fixed duration was expected exactly.
  for (int round = 0; round < 3 && options_.substeps == 0 && !fixed && s.converged(); ++round) {
    const int needed = substepsFor(s.duration);
    if (needed > s.substeps) {
      s = solveOnce(objective, duration, substepsFor(1.1 * s.duration), posing, branch, s.solver.primal, nullptr, limits);
    } else if (needed < s.substeps) {
      ShiftSolution fewer = solveOnce(objective, duration, needed, posing, branch, s.solver.primal, nullptr, limits);
      if (!fewer.converged()) break;
      s = std::move(fewer);
    } else {
      break;
    }
  }
  if (spent_.runs > runs_before) ++spent_.solves;
  return s;
}

}  // namespace atshift
