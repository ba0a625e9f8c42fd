#include "atshift/optimization/shift_optimizer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>

#include "atshift/core/domain_error.hpp"
#include "atshift/core/format_number.hpp"
#include "atshift/ocp/elastic_nlp.hpp"
#include "atshift/ocp/multi_phase_shooting.hpp"
#include "atshift/optimization/grid_replay.hpp"
#include "atshift/optimization/infeasibility_verdict.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/optimization/staged_shift_solver.hpp"
#include "atshift/optimization/trade_off_knee.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

ShiftOptimizer::ShiftOptimizer(const ShiftProblem& problem, ShiftSolveOptions options)
    : problem_(problem), options_(std::move(options)), duration_upper_(problem.durationUpper()) {}

ocp::GridTrajectory ShiftOptimizer::resample(const ocp::GridTrajectory& coarse, int intervals) {
  const int Nc = static_cast<int>(coarse.U.cols());
  ocp::GridTrajectory fine;
  fine.t_final = coarse.t_final;
  fine.X.resize(coarse.X.rows(), intervals + 1);
  fine.U.resize(coarse.U.rows(), intervals);
  for (int k = 0; k <= intervals; ++k) {
    const double s = static_cast<double>(k) * Nc / intervals;  // position on the coarse grid
    const int i = std::min(static_cast<int>(s), Nc - 1);
    const double a = s - i;
    fine.X.col(k) = (1.0 - a) * coarse.X.col(i) + a * coarse.X.col(i + 1);
  }
  for (int k = 0; k < intervals; ++k)
    fine.U.col(k) = coarse.U.col(std::min(static_cast<int>((k + 0.5) * Nc / intervals), Nc - 1));
  return fine;
}

int substepsFor(const ShiftProblem& problem, const ShiftSolveOptions& options, double duration) {
  if (options.substeps > 0) return options.substeps;
  const double steps = duration / (options.intervals * problem.largestSafeStep(duration));
  return std::max(ShiftSolveOptions::kMinimumSubsteps, static_cast<int>(std::ceil(steps)));
}

double longestForGivenSubsteps(const ShiftProblem& problem, const ShiftSolveOptions& options) {
  return options.substeps > 0 ? problem.longestResolvedDuration(options.intervals * options.substeps) : ocp::kInfinity;
}

int ShiftOptimizer::substepsFor(double duration) const { return atshift::substepsFor(problem_, options_, duration); }

double ShiftOptimizer::longestForGivenSubsteps() const { return atshift::longestForGivenSubsteps(problem_, options_); }

bool ShiftOptimizer::affordable(double duration) const {
  return options_.substeps > 0 || substepsFor(duration) <= kAffordableSubsteps;
}

const char* toString(ShiftEnd end) { return end == ShiftEnd::Sync ? "sync" : "steady"; }

struct ShiftOptimizer::Transcription {
  std::unique_ptr<ocp::MultipleShooting> single;   // steady ends
  std::unique_ptr<ocp::MultiPhaseShooting> multi;  // inertia phase, then settle phase
  ocp::Nlp& nlp() { return single ? static_cast<ocp::Nlp&>(*single) : static_cast<ocp::Nlp&>(*multi); }
  /// The inertia phase; its variables come first in w either way.
  const ocp::MultipleShooting& inertia() const { return single ? *single : multi->phase(0); }
  void unpack(const Eigen::VectorXd& w, ShiftSolution& solution) const {
    if (single) {
      solution.grid = single->unpack(w);
      solution.settle_grid = ocp::GridTrajectory{};
      return;
    }
    std::vector<ocp::GridTrajectory> grids = multi->unpack(w);
    solution.grid = std::move(grids[0]);
    solution.settle_grid = std::move(grids[1]);
    solution.settle_substeps = multi->phase(1).substeps();
  }
};

ShiftOptimizer::Transcription ShiftOptimizer::transcribe(ShiftObjective objective, double duration, double longest,
                                                         int substeps) const {
  Transcription t;
  const ocp::MultipleShootingOptions inertia{options_.intervals, substeps};
  if (options_.end == ShiftEnd::Steady) {
    t.single = std::make_unique<ocp::MultipleShooting>(
        free_slip_directions_ ? problem_.ocpWithFreeSlipDirections(objective, duration, longest, jerk_bound_)
                              : problem_.ocp(objective, duration, longest, jerk_bound_),
        inertia);
  } else {
    const int N1 = options_.settle_intervals;
    // The settle phase's steps resolve the fastest mode up to three settle horizons; a free
    // settle duration is capped there (a solution on the cap is reported as such).
    const double settle = std::max(problem_.settleHorizon(), settle_for_min_jerk_);
    const int M1 = options_.substeps > 0
                       ? options_.substeps
                       : std::max(ShiftSolveOptions::kMinimumSubsteps,
                                  static_cast<int>(std::ceil(3.0 * settle / (N1 * problem_.largestSafeStep(3.0 * settle)))));
    ocp::MultiPhaseProblem p =
        problem_.syncEnded(objective, duration, longest, inertia, {N1, M1}, settle_for_min_jerk_, settle_time_weight_,
                           jerk_bound_);
    ocp::OcpProblem& second = p.phases[1].problem;
    if (second.freeFinalTime()) second.t_final_upper = std::min(second.t_final_upper, problem_.longestResolvedDuration(N1 * M1));
    const double safe = problem_.largestSafeStep(second.t_final_upper);
    if (!second.freeFinalTime() && second.t_final_upper / (N1 * M1) > safe * (1.0 + 1e-12))
      throw UnsafeStepError("the settle phase's RK4 step exceeds the largest safe step " + std::to_string(safe) + " s");
    t.multi = std::make_unique<ocp::MultiPhaseShooting>(std::move(p));
  }
  return t;
}

Eigen::VectorXd ShiftOptimizer::pack(const ocp::GridTrajectory& inertia, const ocp::GridTrajectory* settle) const {
  // The layout of w does not depend on M or on the objective.
  const Transcription layout = transcribe(ShiftObjective::MinTime, 0.0, ocp::kInfinity, 1);
  if (layout.single) return layout.single->pack(inertia);
  const int N1 = options_.settle_intervals;
  ocp::GridTrajectory second = settle && settle->U.cols() > 0 ? *settle : problem_.settleGuess(N1);
  if (second.U.cols() != N1) second = resample(second, N1);
  if (!(settle && settle->U.cols() > 0)) second.t_final = problem_.settleHorizon();
  return layout.multi->pack({inertia, second});
}

double ShiftOptimizer::guessDuration() const {
  return options_.end == ShiftEnd::Sync ? 3.0 * std::min(problem_.syncScale(), problem_.timeScale()) : problem_.timeScale();
}

Eigen::VectorXd ShiftOptimizer::startFrom(const ShiftSolution* warm, double duration) const {
  // A steady end reached in two stages starts the one-phase form from its two phases joined.
  if (warm && warm->in_two_stages && options_.end == ShiftEnd::Steady) {
    ocp::GridTrajectory joined = problem_.joinedAtSynchronisation(warm->grid, warm->settle_grid, options_.intervals);
    if (duration > 0.0) joined.t_final = duration;
    return pack(joined, nullptr);
  }
  ocp::GridTrajectory guess = warm ? warm->grid : problem_.linearGuess(options_.intervals, guessDuration());
  if (guess.U.cols() != options_.intervals) guess = resample(guess, options_.intervals);
  if (duration > 0.0) guess.t_final = duration;
  return pack(guess, warm ? &warm->settle_grid : nullptr);
}

Eigen::VectorXd ShiftOptimizer::linearStart(double duration) const {
  return pack(problem_.linearGuess(options_.intervals, duration), nullptr);
}

ShiftSolution ShiftOptimizer::solveOnce(ShiftObjective objective, double duration, int substeps, const Eigen::VectorXd& w0,
                                        const ocp::SolverResult* warm, int max_iterations, double max_seconds,
                                        const std::string& mu_strategy) {
  const Powertrain& pt = problem_.powertrain();
  if (!problem_.loadRows().empty() || !hasLoadLimits(pt))
    return solveTranscribed(objective, duration, substeps, w0, warm, max_iterations, max_seconds, mu_strategy);
  // The mask is this solve's: every row again afterwards, also when a solve throws.
  struct Restore {
    ShiftProblem& problem;
    ~Restore() { problem.setLoadRows({}); }
  } restore{problem_};
  std::vector<char> mask(static_cast<std::size_t>(1 + pt.gearbox().numGearsets()), 0);
  problem_.setLoadRows(mask);
  ShiftSolution s = solveTranscribed(objective, duration, substeps, w0, warm, max_iterations, max_seconds, mu_strategy);
  for (std::size_t round = 0; round < mask.size(); ++round) {
    // A solve that failed with fewer rows fails with more too (rows only take shifts away).
    if (!s.converged() && s.solver.status != ocp::SolveStatus::AtArtificialBound) return s;
    std::string first;
    const std::vector<int> broken = loadLimitsBroken(s, objective, duration, substeps, &first);
    if (broken.empty()) return s;
    for (int id : broken) mask[static_cast<std::size_t>(id)] = 1;
    problem_.setLoadRows(mask);
    ShiftSolution with = solveTranscribed(objective, duration, substeps, s.solver.primal, nullptr, max_iterations,
                                          max_seconds, mu_strategy);
    if (!with.converged() && with.message.empty())
      with.message = "with fewer load rows the solution breaks " + first + "; with its rows it did not converge";
    s = std::move(with);
  }
  return s;
}

std::vector<int> ShiftOptimizer::loadLimitsBroken(const ShiftSolution& solution, ShiftObjective objective,
                                                  double duration, int substeps, std::string* first) {
  const std::vector<char> mask = problem_.loadRows();
  problem_.setLoadRows({});  // every row for the check
  Transcription transcription =
      transcribe(objective, duration, std::min(duration_upper_, longestForGivenSubsteps()), substeps);
  problem_.setLoadRows(mask);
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

ShiftSolution ShiftOptimizer::solveTranscribed(ShiftObjective objective, double duration, int substeps,
                                               const Eigen::VectorXd& w0, const ocp::SolverResult* warm,
                                               int max_iterations, double max_seconds, const std::string& mu_strategy) {
  const int N = options_.intervals;
  // A given M caps a free duration where its step would stop resolving the fastest mode.
  const double resolved = problem_.longestResolvedDuration(N * substeps);
  const double safe = problem_.largestSafeStep(resolved);
  const double longest = std::min(duration_upper_, longestForGivenSubsteps());
  Transcription transcription = transcribe(objective, duration, longest, substeps);
  ocp::Nlp& nlp = transcription.nlp();
  ocp::IpoptOptions ipopt = options_.ipopt;
  ipopt.max_iterations = std::min(ipopt.max_iterations, max_iterations);
  ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, max_seconds);
  if (!mu_strategy.empty()) ipopt.mu_strategy = mu_strategy;
  if (without_pivoting_) ipopt.mumps_pivot_tolerance = 0.0;
  const bool same_structure = warm && warm->constraint_multipliers.size() == nlp.numConstraints();
  ipopt.warm_start = same_structure;
  if (budget_end_ >= 0.0) {
    const double remaining = budget_end_ - spent_.seconds;
    if (!(remaining > 0.0))
      return unsolved(objective, substeps, w0, ocp::SolveStatus::MaximumTime, budgetSpent(), &transcription);
    ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, remaining);
  }
  // A stop was asked for (Ctrl-C): every further solve of a sweep or front ends at once.
  if (ipopt.stop_requested && ipopt.stop_requested())
    return unsolved(objective, substeps, w0, ocp::SolveStatus::Interrupted, "", &transcription);
  ShiftSolution solution;
  solution.objective = objective;
  solution.substeps = substeps;
  solution.solver = ocp::solveWithIpopt(nlp, w0, ipopt, same_structure ? warm : nullptr);
  spent_.addRun(solution.solver);
  transcription.unpack(solution.solver.primal, solution);
  evaluate(solution, transcription);
  const ocp::OcpProblem& p = transcription.inertia().problem();
  if (!solution.converged() && p.freeFinalTime() && p.t_final_upper < duration_upper_) {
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
      else if (p.t_final_upper < duration_upper_)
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
  return solution;
}

ShiftSolution ShiftOptimizer::solve(ShiftObjective objective, double duration, const Eigen::VectorXd& w0,
                                    const ocp::SolverResult* warm, int max_iterations, double max_seconds,
                                    const std::string& mu_strategy) {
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
  ShiftSolution s = solveOnce(objective, duration, M, w0, warm, max_iterations, max_seconds, mu_strategy);
  // A pedal shift's end holds the fuel branch chosen at the reference end (quasi_steady_end.hpp);
  // the free end speed can take it onto the other one: solve again on that branch from here.
  if (s.converged() && problem_.pedal() && !endFuelProblem(s).empty()) {
    const EndFuel chosen = problem_.endFuelBranch();
    problem_.setEndFuelBranch(chosen == EndFuel::Demand ? EndFuel::FullLoad : EndFuel::Demand);
    ShiftSolution other = solveOnce(objective, duration, M, s.solver.primal, nullptr, max_iterations, max_seconds, mu_strategy);
    const std::string problem = other.converged() ? endFuelProblem(other) : "it did not converge on the other branch";
    if (other.converged() && problem.empty()) {
      s = std::move(other);
    } else {
      problem_.setEndFuelBranch(chosen);
      s.message = endFuelProblem(s) + "; " + problem;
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
      s = solveOnce(objective, duration, substepsFor(1.1 * s.duration), s.solver.primal, nullptr, max_iterations,
                    max_seconds, mu_strategy);
    } else if (needed < s.substeps) {
      ShiftSolution fewer = solveOnce(objective, duration, needed, s.solver.primal, nullptr, max_iterations, max_seconds,
                                      mu_strategy);
      if (!fewer.converged()) break;
      s = std::move(fewer);
    } else {
      break;
    }
  }
  if (spent_.runs > runs_before) ++spent_.solves;
  return s;
}

std::optional<Eigen::VectorXd> endStateInTargetGear(const ShiftProblem& problem, const ShiftSolution& s) {
  if (s.settle_grid.X.cols() > 0) return Eigen::VectorXd(s.settle_grid.X.col(s.settle_grid.X.cols() - 1));
  if (s.grid.X.cols() > 0) return problem.targetState(s.grid.X.col(s.grid.X.cols() - 1));
  return std::nullopt;
}

std::string ShiftOptimizer::endFuelProblem(const ShiftSolution& s) const {
  const std::optional<Eigen::VectorXd> end = endStateInTargetGear(problem_, s);
  return end ? problem_.endFuelProblem(*end) : "";
}

std::string ShiftOptimizer::budgetSpent() const {
  return formatMessage("the time budget of %.4g s for this result ran out", options_.time_budget);
}

// The budget of one result, opened by the outermost public solve and closed when it returns or
// throws; the inner ones (minTime's min-jerk homotopy) spend from it.
class ShiftOptimizer::Budget {
 public:
  explicit Budget(ShiftOptimizer& o) : o_(o), outer_(o.budget_end_ < 0.0) {
    if (outer_ && o.options_.time_budget > 0.0) o.budget_end_ = o.spent_.seconds + o.options_.time_budget;
  }
  ~Budget() {
    if (outer_) o_.budget_end_ = -1.0;
  }
  Budget(const Budget&) = delete;
  Budget& operator=(const Budget&) = delete;

 private:
  ShiftOptimizer& o_;
  bool outer_;
};

template <class Solve>
ShiftSolution ShiftOptimizer::asResult(const Solve& solve) {
  const Budget budget(*this);
  const Spent before = spent_;
  ShiftSolution s = solve();
  s.total_iterations = spent_.iterations - before.iterations;
  s.total_solve_time = spent_.wall_seconds - before.wall_seconds;
  s.total_cpu_time = spent_.seconds - before.seconds;
  return s;
}

ShiftSolution ShiftOptimizer::minTime(const ShiftSolution* warm) {
  return asResult([&] { return minTimeFromLadder(warm); });
}

namespace {
/// Sets a member for a scope, also if the scope throws.
template <class T>
struct Scoped {
  Scoped(T& member, T value) : member_(member), before_(member) { member_ = value; }
  ~Scoped() { member_ = before_; }
  Scoped(const Scoped&) = delete;
  Scoped& operator=(const Scoped&) = delete;
  T& member_;
  const T before_;
};
}  // namespace

ShiftSolution ShiftOptimizer::minTimeFrom(const ShiftSolution& start, int max_iterations) {
  // The duration's upper bound admits kWarmStartReach times the start's: the bound comes from the
  // time scale estimated at the start point (ShiftProblem::durationUpper), which near converter
  // stall can lie far below the shift (the hauler's 7-8 at 7.7 km/h: 23 ms, where its shortest
  // shift takes 0.2 s), while a neighbouring problem's duration is the better scale. The
  // continuation start is otherwise cut to the bound and the solve fails (then from nothing, the
  // whole ladder: 17 s for 7-8 at 8.7 km/h, against 0.8 s from its neighbour). A solution on the
  // bound is still reported as at an artificial bound.
  const Scoped<double> reach(duration_upper_, std::max(duration_upper_, kWarmStartReach * start.shiftDuration()));
  return asResult([&] {
    return solve(ShiftObjective::MinTime, 0.0, startFrom(&start, 0.0), nullptr,
                 std::min(max_iterations, options_.ipopt.max_iterations));
  });
}

namespace {
/// A result min T's ladder returns: converged, or on an artificial bound (reported as such).
bool usable(const ShiftSolution& s) { return s.converged() || s.solver.status == ocp::SolveStatus::AtArtificialBound; }
}  // namespace

ShiftSolution ShiftOptimizer::minTimeFromLadder(const ShiftSolution* warm) {
  // An end no gear holds is infeasible for any duration: said at once, with the element and the
  // torque (infeasibility_verdict.hpp), instead of after the ladder's every attempt.
  if (const std::string why = endsBeyondCapacity(problem_); !why.empty() && !warm) {
    ShiftSolution s = unsolved(ShiftObjective::MinTime, substepsFor(guessDuration()), linearStart(guessDuration()),
                               ocp::SolveStatus::Infeasible, "infeasible: " + why);
    s.attempts = 0;
    return s;
  }
  if (options_.stages == StagePolicy::Always && stageable() && !warm) {
    int attempts = 0;
    std::string why;
    std::optional<ShiftSolution> staged = inStages(attempts, why);
    if (staged) {
      staged->attempts = attempts;
      return std::move(*staged);
    }
    // What the stages did is said with the one-phase result below, whatever it is.
    ShiftSolution s = minTimeFromOnePhase(warm);
    s.message += (s.message.empty() ? "" : "; ") + why;
    s.attempts += attempts;
    return s;
  }
  return minTimeFromOnePhase(warm);
}

bool ShiftOptimizer::stageable() const {
  return options_.end == ShiftEnd::Steady && problem_.shift().off_going.size() >= 2;
}

bool ShiftOptimizer::stagesAfterFirstAttempts() const { return options_.stages == StagePolicy::Auto && stageable(); }

ShiftSolution ShiftOptimizer::minTimeFromOnePhase(const ShiftSolution* warm) {
  const int limit = options_.ipopt.max_iterations;
  // From nothing, the first attempt gets fewer iterations: the solves that converge from the
  // linear guess take tens to hundreds, and one that has not after kFirstAttemptIterations is
  // better restarted from the homotopy below than continued (Ipopt's MUMPS workspace only grows,
  // and the iterations of a long failing solve become 20 times dearer).
  ShiftSolution s = solve(ShiftObjective::MinTime, 0.0, startFrom(warm, 0.0), nullptr,
                          warm ? limit : std::min(limit, kFirstAttemptIterations));
  if (usable(s) || warm) return s;
  int attempts = 1;
  const Eigen::VectorXd last_iterate = s.solver.primal;
  const double T = guessDuration();
  // The second attempt, from the same start, factors the KKT systems without numerical
  // pivoting, and so do the restarts of the ladder below. Where the first failed, its
  // multipliers typically diverged, and MUMPS's threshold pivoting (even at 1e-8) then delays so
  // many pivots that its workspace is reallocated again and again and one iteration takes from
  // seconds to over a minute: the hauler's 3-2 at 7.375 km/h spent a 60 s budget in 2 attempts
  // with it, and converges in 74 iterations (1.3 s) without it. Not for every solve: the first
  // attempt and the homotopy keep the pivoting, with which some solves converge that do not
  // without it (the hauler's 5-4 at 3.56 km/h: the homotopy's min-jerk shift).
  ++attempts;
  {
    const Scoped<bool> pivoting_off(without_pivoting_, true);
    s = solve(ShiftObjective::MinTime, 0.0, linearStart(T), nullptr, std::min(limit, kFirstAttemptIterations));
  }
  if (usable(s)) {
    s.attempts = attempts;
    return s;
  }
  // A shift that swaps two or more element pairs at once, which the one-phase form has not made
  // from its first starts: in stages through an intermediate gear, as a controller makes it
  // (staged_shift_problem.hpp). Before the homotopy and the ladder, whose further attempts at
  // the one phase cost the most and find it rarely: the hauler's 9-5 at 15 km/h spent 30 s in
  // them to end in the two stages of the sync end at 0.32 s, in stages through gear 7 it takes
  // 3.6 s to 0.178 s; the car's 1-4 at 20 km/h ran past 10 minutes in them.
  std::string unstaged;  // why one phase failed and the stages did not help, by the elements' names
  if (stagesAfterFirstAttempts() && !outOfBudget()) {
    std::optional<ShiftSolution> staged = inStages(attempts, unstaged);
    if (staged) {
      staged->attempts = attempts;
      return std::move(*staged);
    }
  }
  // A homotopy: a long shift is an easy problem (the slips have time to close, the friction
  // directions hold with room to spare), and its smoothest solution is a feasible start from
  // which min T only has to shorten the shift. It also tests the duration's upper bound, which
  // comes from an estimate of the time scale: where the shortest shift is longer (a converter
  // near stall must first recover the vehicle speed lost, 7-8 at 1.8 km/h takes 19 time
  // scales), a feasible min-jerk shift longer than the bound moves the bound to its duration.
  // A given M resolves the fastest mode up to a duration; the homotopy stays below it.
  const double resolved = longestForGivenSubsteps() * (1.0 - 1e-9);
  for (double d = problem_.durationUpper(); d <= kHomotopyReach * problem_.durationUpper() * (1.0 + 1e-12);
       d *= kHomotopyGrowth) {
    const double trial = std::min(d, resolved);
    if (!affordable(trial) || outOfBudget()) break;
    ++attempts;
    const ShiftSolution smooth = minJerk(trial, nullptr, kFirstAttemptIterations);
    if (!smooth.converged()) {
      if (trial < d) break;
      continue;
    }
    duration_upper_ = std::max(problem_.durationUpper(), trial);
    ++attempts;
    s = solve(ShiftObjective::MinTime, 0.0, startFrom(&smooth, 0.0), nullptr, limit);
    if (usable(s)) {
      s.attempts = attempts;
      return s;
    }
    break;
  }
  // With the steady end, next from the shift ended at synchronisation, and where that fails
  // too, the diagnosis from it (fromSyncEnded). After the homotopy: placed second, it cost the
  // hauler's 3-2 (which the second attempt solves) the budget at 7 of its 12 runs in the sweep.
  if (options_.end == ShiftEnd::Steady && !outOfBudget()) {
    std::optional<ShiftSolution> joined = fromSyncEnded(attempts);
    if (joined && (usable(*joined) ||
                   joined->not_representable)) {
      joined->attempts = attempts;
      return std::move(*joined);
    }
  }
  const std::vector<std::pair<Eigen::VectorXd, std::string>> ladder{
      {linearStart(T), "monotone"}, {last_iterate, ""}, {linearStart(0.5 * T), ""}, {linearStart(2.0 * T), ""}};
  bool cut_short = false;  // the budget stopped the ladder before its end
  for (const auto& [start, mu] : ladder) {
    if (outOfBudget()) {
      cut_short = true;
      break;
    }
    ++attempts;
    const Scoped<bool> pivoting_off(without_pivoting_, true);
    s = solve(ShiftObjective::MinTime, 0.0, start, nullptr, limit, 1e6, mu);
    if (s.converged()) break;
  }
  if (!s.converged() && s.solver.status != ocp::SolveStatus::Interrupted && options_.end == ShiftEnd::Steady &&
      !outOfBudget())
    diagnoseSlipDirections(s, attempts, linearStart(guessDuration()));
  if (s.solver.status == ocp::SolveStatus::LocalInfeasibility && !s.not_representable &&
      options_.end == ShiftEnd::Steady && !outOfBudget())
    judgeLocalInfeasibility(s, attempts);
  if (!s.converged() && !unstaged.empty()) s.message += (s.message.empty() ? "" : "; ") + unstaged;
  if (!s.converged() && outOfBudget() && (cut_short || s.solver.status == ocp::SolveStatus::MaximumTime)) {
    s.solver.status = ocp::SolveStatus::MaximumTime;
    // One sentence, with the count (an attempt that found the budget spent said only that).
    const bool said = s.message == budgetSpent();
    s.message = budgetSpent() + formatMessage(" after %.0f attempt", attempts) + (attempts == 1 ? "" : "s") +
                (s.message.empty() || said ? "" : "; " + s.message);
  }
  s.attempts = attempts;
  return s;
}

ShiftSolution ShiftOptimizer::solveEndingAtSync(double settle_time_weight, const ShiftSolution* from, int max_iterations,
                                                SyncSolve kind) {
  // Leaves nothing behind: the end mode, the settle weight, and the end-fuel branch that a pedal
  // shift's solve may switch (solve()) on the settle phase's end state, unless the solution is
  // kept as a result (a usable one in two stages).
  const Scoped<ShiftEnd> end(options_.end, ShiftEnd::Sync);
  const Scoped<double> weight(settle_time_weight_, settle_time_weight);
  const EndFuel branch = problem_.endFuelBranch();
  ShiftSolution s;
  try {
    // The start is packed here, in the sync end's layout.
    s = solve(ShiftObjective::MinTime, 0.0, from ? from->solver.primal : startFrom(nullptr, 0.0), nullptr, max_iterations);
  } catch (const UnsafeStepError& e) {  // a given --substeps too few for the settle phase
    s.solver.status = ocp::SolveStatus::InvalidProblem;
    s.message = e.what();
  }
  if (!(kind == SyncSolve::Result && usable(s))) problem_.setEndFuelBranch(branch);
  return s;
}

std::optional<ShiftSolution> ShiftOptimizer::fromSyncEnded(int& attempts) {
  // The sync end asks less of the inertia phase (its slips zero at T_0, the settling after it
  // to the locked gear with only the fuel to steer), and it converges from the linear guess
  // where the steady end does not: the hauler's input-clutch swaps (docs/model.md §22). Its
  // two phases joined are a shift that ends where the steady end does (the target gear's end
  // point; a power-off pedal shift's free settle phase only near it) with every slip on its side,
  // a start from which min T only has to shorten the settling. It is not always a shift of
  // this form: after synchronisation the on-coming elements hold with whatever reaction the
  // gear needs, which may be against their slip direction (the hauler's 9-5 at road load:
  // both), while here an element's torque keeps its friction direction at zero slip too. Such a
  // shift is the steady end in two stages (solveInTwoStages), tried next; under the friction law
  // alone (the diagnosis) it is a shift too, so the diagnosis starts from it.
  ++attempts;
  const ShiftSolution sync =
      solveEndingAtSync(ShiftProblem::kSettleTieBreak, nullptr, std::min(options_.ipopt.max_iterations, kFirstAttemptIterations),
                        SyncSolve::Start);
  // (A sync end on an artificial bound is no start, and no result of this steady-ended min T.)
  if (!sync.converged() || outOfBudget()) return std::nullopt;
  const ocp::GridTrajectory joined = problem_.joinedAtSynchronisation(sync.grid, sync.settle_grid, options_.intervals);
  // As the homotopy, the one-phase form only at durations whose RK4 steps are affordable (the
  // two stages keep the sync end's grids and steps). The bound admits the joined shift's
  // duration while min T starts from it, and keeps it only if min T converges (the joined shift
  // need not be one of this form).
  std::optional<ShiftSolution> one_phase;
  Eigen::VectorXd start;
  if (affordable(joined.t_final)) {
    const double upper = duration_upper_;
    duration_upper_ = std::max(duration_upper_, joined.t_final * (1.0 + 1e-9));
    start = pack(joined, nullptr);
    ++attempts;
    const EndFuel branch = problem_.endFuelBranch();
    one_phase = solve(ShiftObjective::MinTime, 0.0, start, nullptr, options_.ipopt.max_iterations);
    if (!one_phase->converged()) duration_upper_ = upper;
    if (usable(*one_phase) || one_phase->solver.status == ocp::SolveStatus::Interrupted || outOfBudget()) return one_phase;
    problem_.setEndFuelBranch(branch);  // a failed solve keeps nothing of what it tried
  }
  if (problem_.engineEnd() != EngineEnd::Free) {
    ++attempts;
    ShiftSolution staged = solveInTwoStages(sync);
    if (usable(staged)) {
      staged.message += " (no shift of the one-phase form, whose on-coming torques keep their friction directions to the "
                        "end, was found up to this attempt)";
      return staged;
    }
    if (outOfBudget() || !one_phase) return one_phase;
  }
  if (!one_phase) return std::nullopt;
  diagnoseSlipDirections(*one_phase, attempts, start);
  if (one_phase->not_representable)
    one_phase->message += formatMessage(
        "; with --end sync (the on-coming elements lock at synchronisation) it synchronises at %.4g s", sync.duration);
  return one_phase;
}

ShiftSolution ShiftOptimizer::minTimeInTwoStages(const ShiftSolution& sync_ended) {
  if (options_.end != ShiftEnd::Steady)
    throw std::invalid_argument("minTimeInTwoStages: the two stages reach the steady end; this optimizer ends at synchronisation");
  if (!(sync_ended.converged() && sync_ended.objective == ShiftObjective::MinTime) ||
      sync_ended.settle_grid.U.cols() != options_.settle_intervals || sync_ended.grid.U.cols() != options_.intervals)
    throw std::invalid_argument("minTimeInTwoStages: the start is not a converged sync-ended min T on this optimizer's grids");
  return asResult([&] { return solveInTwoStages(sync_ended); });
}

ShiftSolution ShiftOptimizer::solveInTwoStages(const ShiftSolution& sync) {
  // Where the one-phase form finds no shift even from the joined sync-ended one, the shift may
  // need an on-coming element to hold against its slip direction before the end, which only a
  // locked element can: the hauler's 9-5 at road load, whose K1 and B1 hold gear 5's steady
  // point with reactions against theirs (docs/model.md §22). The sync end's two phases are such
  // a shift; weighing the settle phase's duration like the synchronisation time makes min T the
  // time to the steady point, the steady end's own objective. It starts from the sync-ended
  // min T's primal point, which has the same variables: not from its multipliers, which belong
  // to the tie-break's objective (the 9-5: 85 iterations so, 84 with them).
  if (problem_.engineEnd() == EngineEnd::Free)
    throw std::invalid_argument("minTimeInTwoStages: a power-off pedal shift ends with the engine free, at no steady point");
  // The lock may come later than the one-phase bound on the duration allows: that bound comes
  // from the time scale at the start, and the hauler's 3-2 at 2.99 km/h (T_s 4.4 ms) locked on it,
  // at 20·T_s. In two stages the lock is bounded as the settling is (ShiftProblem::settleUpper).
  const Scoped<double> bound(duration_upper_, std::max(duration_upper_, problem_.settleUpper()));
  ShiftSolution staged = solveEndingAtSync(1.0, &sync, options_.ipopt.max_iterations, SyncSolve::Result);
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

std::optional<ShiftSolution> ShiftOptimizer::inStages(int& attempts, std::string& why) {
  const Gearbox& box = problem_.powertrain().gearbox();
  const std::string swap = swappedElements(box, problem_.shift());
  const std::string one_phase = options_.stages == StagePolicy::Always
                                    ? "the swap of " + swap + " made in stages (asked for)"
                                    : "one inertia phase did not swap " + swap + " at once from its first two starts";
  const std::vector<int> gears = intermediateGears(problem_.powertrain(), problem_.shift());
  if (gears.empty()) {
    why = one_phase + ", and no gear between the two shares the held elements with both to make it in stages";
    return std::nullopt;
  }
  // Each stage's solve as min T's first attempts: a few hundred iterations suffice where the
  // stages converge (113 to 186 on the shifts of benchmarks/RESULTS.md), and the rest of the
  // ladder keeps its budget where they do not.
  ShiftSolveOptions options = options_;
  options.ipopt.max_iterations = std::min(options.ipopt.max_iterations, kStagedIterations);
  std::string tried;
  for (const int through : gears) {
    const double remaining = budget_end_ >= 0.0 ? budget_end_ - spent_.seconds : 0.0;
    if (budget_end_ >= 0.0 && !(remaining > 0.0)) break;
    try {
      const StagedShiftProblem staged(problem_, through);
      ShiftSolution s = minTimeInStages(staged, options, remaining);
      attempts += s.attempts;
      spent_.addSolves(s);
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

ShiftSolution ShiftOptimizer::unsolved(ShiftObjective objective, int substeps, const Eigen::VectorXd& w0,
                                      ocp::SolveStatus status, std::string message,
                                      const Transcription* transcription) const {
  ShiftSolution solution;
  solution.objective = objective;
  solution.substeps = substeps;
  solution.solver.status = status;
  solution.solver.primal = w0;
  solution.message = std::move(message);
  if (transcription) {
    transcription->unpack(w0, solution);
  } else {
    transcribe(objective, 0.0, std::min(duration_upper_, longestForGivenSubsteps()), substeps).unpack(w0, solution);
  }
  return solution;
}

void ShiftOptimizer::judgeLocalInfeasibility(ShiftSolution& failed, int& attempts) {
  // Ipopt's local infeasibility found no feasible point; whether there is one, the minimum-
  // violation problem tells (ocp/elastic_nlp.hpp): the shift's limits, capacities and end
  // relaxed under an l1 penalty, the dynamics kept. Its durations start past the time scale's
  // bound (an artificial one, which near converter stall lies far below the shift: the hauler's
  // 2-1 at 2.17 km/h, pedal 1, has a bound of 21 ms and a shortest shift of 0.166 s) and widen
  // while its least violation sits on their bound: a verdict is never the bound's.
  double longest = std::max(duration_upper_, kHomotopyReach * problem_.durationUpper());
  // From the slowest shift admitted: the l1 problem is not convex, and from the time scale's
  // linear guess it found a least violation at a shift of 1.2 ms for that 2-1, where a slow
  // shift is feasible.
  Eigen::VectorXd start = linearStart(longest);
  for (int round = 0;; ++round) {
    longest = std::min(longest, longestForGivenSubsteps());
    const int M = substepsFor(longest);
    Transcription transcription = transcribe(ShiftObjective::MinTime, 0.0, longest, M);
    ocp::IpoptOptions ipopt = options_.ipopt;
    ipopt.max_iterations = std::min(ipopt.max_iterations, kVerdictIterations);
    if (budget_end_ >= 0.0) ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, budget_end_ - spent_.seconds);
    ++attempts;
    const ocp::MinimumViolation least =
        ocp::solveMinimumViolation(*transcription.single, start, ipopt, kViolationTolerance);
    ++spent_.solves;
    spent_.addRun(least.solver);
    const double t_final = least.w[transcription.single->timeIndex()];
    const bool on_bound = t_final >= longest * (1.0 - 1e-6);
    if (least.feasible()) {
      // A feasible shift exists after all: min T from it, its duration admitted.
      duration_upper_ = std::max(duration_upper_, t_final * (1.0 + 1e-6));
      ++attempts;
      ShiftSolution again = solve(ShiftObjective::MinTime, 0.0, least.w, nullptr, options_.ipopt.max_iterations);
      if (usable(again)) {
        failed = std::move(again);
        return;
      }
      failed.message += std::string(failed.message.empty() ? "" : "; ") +
                        formatMessage("no feasible point found, though the minimum-violation problem found a feasible "
                                      "shift of %.4g s, from which min T did not converge either",
                                      t_final);
      return;
    }
    if (least.evidence() && !on_bound) {
      failed.solver.status = ocp::SolveStatus::Infeasible;
      std::string named;
      const std::size_t shown = std::min<std::size_t>(least.violated.size(), kViolationsNamed);
      for (std::size_t i = 0; i < shown; ++i)
        named += (i ? "; " : "") + describeViolation(problem_, *transcription.single, least.violated[i], t_final);
      failed.message = formatMessage("infeasible: the least violation of the shift's limits (a minimum-violation "
                                     "problem solved to optimality, at %.4g s within durations up to %.4g s) leaves "
                                     "%.0f of them violated: ",
                                     t_final, longest, static_cast<double>(least.violated.size())) +
                       named + (least.violated.size() > shown ? "; ..." : "");
      return;
    }
    const double wider = kHomotopyGrowth * longest;
    const bool widen = least.evidence() && on_bound && round + 1 < kVerdictRounds && affordable(wider) &&
                       wider <= longestForGivenSubsteps() && !outOfBudget();
    if (!widen) {
      failed.message += std::string(failed.message.empty() ? "" : "; ") +
                        (least.evidence()
                             ? formatMessage("no feasible point found, and no verdict: the least violation of the "
                                             "shift's limits sits on the longest duration admitted (%.4g s)",
                                             longest)
                             : "no feasible point found, and no verdict: the minimum-violation problem did not "
                               "converge (" + std::string(ocp::toString(least.solver.status)) + ")");
      return;
    }
    longest = wider;
    start = least.w;  // the least violation so far, a start on its way to a longer shift
  }
}

void ShiftOptimizer::diagnoseSlipDirections(ShiftSolution& failed, int& attempts, const Eigen::VectorXd& start) {
  // The friction law alone (tau·slip <= 0) instead of fixed directions: a superset of the
  // shifts of this form. Its optimum, where it keeps every slip on its side, is one of them.
  ++attempts;
  ShiftSolution relaxed;
  {
    const Scoped<bool> scope(free_slip_directions_, true);  // the relaxed form only for this solve
    relaxed = solve(ShiftObjective::MinTime, 0.0, start, nullptr, std::min(options_.ipopt.max_iterations, kFirstAttemptIterations));
  }
  if (!relaxed.converged()) return;  // no shift either way: the failure stands
  const std::string changed = slipsAgainstTheirDirections(relaxed.grid);
  if (changed.empty()) {
    // Feasible here: min T from it.
    ++attempts;
    ShiftSolution again = solve(ShiftObjective::MinTime, 0.0, relaxed.solver.primal, nullptr, options_.ipopt.max_iterations);
    if (usable(again)) {
      failed = std::move(again);
    } else {
      failed.message += std::string(failed.message.empty() ? "" : "; ") +
                        formatMessage("under the friction law alone a shift of %.4g s keeps every slip on its side, "
                                      "but min T from it did not converge either",
                                      relaxed.duration);
    }
    return;
  }
  failed.not_representable = true;
  failed.message = formatMessage("not representable: no shift with the slip directions of this form was found, and the "
                                 "shortest one under the friction law alone (%.4g s) needs a slip to change sign: ",
                                 relaxed.duration) + changed;
}

std::string ShiftOptimizer::slipsAgainstTheirDirections(const ocp::GridTrajectory& g) const {
  const PowertrainDynamics& m = problem_.model();
  const Gearbox& box = problem_.powertrain().gearbox();
  // The slips at the nodes, where the relaxed problem imposes the friction law (between them a
  // slip may graze zero by round-off of the step, which is no sign change).
  PowertrainDynamicsData data = m.createData();
  const int N = static_cast<int>(g.U.cols());
  std::string changed;
  for (int k = 0; k < m.state().s; ++k) {
    double size = 0.0, wrong = 0.0;
    for (int i = 0; i <= N; ++i) {
      m.calc(data, g.X.col(i), g.U.col(std::min(i, N - 1)), TableBounds::Extend);
      const double slip = data.values[m.nx() + m.outputs().slip(k)];
      size = std::max(size, std::abs(slip));
      wrong = std::max(wrong, -problem_.slipSigns()[k] * slip);
    }
    if (wrong > kSlipSignTolerance * std::max(size, 1.0))
      changed += (changed.empty() ? "" : ", ") + box.elements[m.slipping()[k]].name +
                 formatMessage(" (%.3g rad/s against its direction, %.3g at most with it)", wrong, size);
  }
  return changed;
}

ShiftSolution ShiftOptimizer::minJerk(double duration, const ShiftSolution* warm) {
  return minJerk(duration, warm, options_.ipopt.max_iterations);
}

void ShiftOptimizer::settleMinJerkAfter(const ShiftSolution* start) {
  if (problem_.settleHorizonGiven()) settle_for_min_jerk_ = problem_.settleHorizon();
  else if (options_.end == ShiftEnd::Sync && start && start->objective == ShiftObjective::MinTime &&
           start->settle_grid.U.cols() > 0)
    settle_for_min_jerk_ = start->settle_grid.t_final;
}

ShiftSolution ShiftOptimizer::minJerk(double duration, const ShiftSolution* warm, int max_iterations) {
  settleMinJerkAfter(warm);
  const ocp::SolverResult* duals = warm && warm->objective == ShiftObjective::MinJerk ? &warm->solver : nullptr;
  return asResult([&] {
    return solve(ShiftObjective::MinJerk, duration, startFrom(warm, duration), duals,
                 std::min(max_iterations, options_.ipopt.max_iterations));
  });
}

ShiftSolution ShiftOptimizer::jerkBoundedMinTimeFrom(double jerk_bound, const ShiftSolution& start, int max_iterations) {
  if (!(jerk_bound > 0.0 && std::isfinite(jerk_bound)))
    throw std::invalid_argument("jerkBoundedMinTimeFrom: the jerk bound must be positive and finite");
  const Scoped<double> bound(jerk_bound_, jerk_bound);
  // With the sync end, the min-A solves after it (a front's points) settle over the settle
  // duration of the min T it starts from, as after minJerk from that min T.
  settleMinJerkAfter(&start);
  return asResult([&] {
    return solve(ShiftObjective::JerkBoundedMinTime, 0.0, startFrom(&start, 0.0), nullptr,
                 std::min(max_iterations, options_.ipopt.max_iterations));
  });
}

ShiftSolution ShiftOptimizer::jerkFloor(const ShiftSolution& shortest, double longest, int max_iterations) {
  const double T0 = shortest.shiftDuration();
  if (!(T0 > 0.0 && longest > T0))
    throw std::invalid_argument("jerkFloor: the longest duration must exceed the shortest's");
  const Scoped<double> upper(duration_upper_, longest);
  return asResult([&] {
    return solve(ShiftObjective::JerkFloor, T0, startFrom(&shortest, std::min(2.0 * T0, longest)), nullptr,
                 std::min(max_iterations, options_.ipopt.max_iterations));
  });
}

ShiftSolution ShiftOptimizer::zeroJerk(const ShiftSolution* warm) {
  return asResult([&] {
    return solve(ShiftObjective::ZeroJerk, 0.0, startFrom(warm, 0.0), nullptr, options_.zero_jerk_max_iterations,
                 options_.zero_jerk_max_seconds);
  });
}

ShiftSolution ShiftOptimizer::endOfFront(const ShiftSolution& min_time, std::string* definition,
                                         const std::function<void(const std::string&)>& progress, FrontEndFirst first) {
  // Its totals are the end search's own solves (not min T's, which is a result of its own).
  const int before = spent_.solves;
  ShiftSolution end = asResult([&] { return searchEndOfFront(min_time, definition, progress, first); });
  end.attempts = spent_.solves - before;
  return end;
}

ShiftSolution ShiftOptimizer::searchEndOfFront(const ShiftSolution& min_time, std::string* definition,
                                               const std::function<void(const std::string&)>& progress,
                                               FrontEndFirst look_first) {
  const double T0 = min_time.shiftDuration();
  // The shift's own jerk decides (shiftJerkIntegral): with the sync end the settle phase keeps
  // the jerk of the target gear settling on its own, which no longer shift removes, so the front
  // ends where the jerk up to synchronisation is below the tolerance (the settle phase's jerk
  // still counts in every point's objective and value).
  const double tolerance = options_.jerk_tolerance_relative * std::max(min_time.shiftJerkIntegral(), 1e-12);
  auto jerk = [](const ShiftSolution& s) {
    return s.converged() ? s.shiftJerkIntegral() : std::numeric_limits<double>::infinity();
  };
  auto smooth = [&](const ShiftSolution& s) { return jerk(s) <= tolerance; };
  auto smoother = [&](const ShiftSolution& a, const ShiftSolution& b) { return jerk(a) < jerk(b); };
  const char* whose = options_.end == ShiftEnd::Sync ? " up to synchronisation" : "";
  // Every converged min-A solve, by duration: the starts of later solves (the nearest one) and
  // the brackets of the floor and of the end. The bracket's and the bisection's solves are
  // warm-started and need tens of iterations; one that needs more than kFirstAttemptIterations
  // counts as not smooth (a failed trial only moves a bracket) rather than run for minutes.
  std::vector<ShiftSolution> tried;
  auto nearest = [&](double T) -> const ShiftSolution* {
    const ShiftSolution* best = &min_time;
    for (const ShiftSolution& s : tried)
      if (std::abs(s.shiftDuration() - T) < std::abs(best->shiftDuration() - T)) best = &s;
    return best;
  };
  auto solveAt = [&](double T) {
    ShiftSolution s = minJerk(T, nearest(T), kFirstAttemptIterations);
    if (progress && s.solver.status != ocp::SolveStatus::Interrupted) {
      char line[200];
      std::snprintf(line, sizeof line, "end search T = %.6g s  A = %-10.4g  %s, %d iterations, %.2f s", T,
                    s.shiftJerkIntegral(), ocp::toString(s.solver.status), s.solver.iterations, s.solver.wall_time);
      progress(line);
    }
    if (s.converged()) {
      auto at = std::lower_bound(tried.begin(), tried.end(), T,
                                 [](const ShiftSolution& a, double d) { return a.duration < d; });
      tried.insert(at, s);
    }
    return s;
  };
  // 1. Widen: a smooth shift a little longer than min T, then doubling the excess over min T up
  // to kDurationRange times min T or the longest duration min T could have had (the jerk-free
  // end can be far longer than min T: with the sync end, or where the converter's slow mode
  // must be eased, 6-7 at 26 km/h ends at 27 min T). The widening also stops where doubling
  // the excess lowers min A by less than the tolerance: more time then buys no smoothness that
  // counts (a jerk floor, below).
  // A given M resolves the fastest mode up to a duration, a chosen one affords
  // kAffordableSubsteps: the widening stays below both, its first step included, and its last
  // step is cut to the limit rather than skipped (a floor can lie between the last doubling and
  // the limit).
  const double affordable_limit = options_.substeps > 0
                                      ? longestForGivenSubsteps()
                                      : problem_.longestResolvedDuration(options_.intervals * kAffordableSubsteps);
  const double longest = (1.0 - 1e-9) * std::min(std::max(duration_upper_, ShiftProblem::kDurationRange * T0),
                                                 affordable_limit);
  // 0. The end in one solve: min T with the jerk bounded by the tolerance (the ε-constraint
  // form, jerkBoundedMinTimeFrom), from min T. Where it converges it is the shortest shift with
  // the jerk at most the tolerance, to the solver's tolerance rather than to a bracket's width,
  // in a tenth of the search's iterations (docs/model.md §16). Where a jerk floor lies above the
  // tolerance (step 2 below) the bounded problem is infeasible: then min A with the duration free
  // finds the floor in one solve, and min T bounded at the floor plus the tolerance is the end.
  // The search remains for where these do not converge. Where the floor is expected
  // (FrontEndFirst::AtFloor: a map's neighbouring cell had one) the floor is solved first, and the
  // bound at the tolerance only where no floor is found inside the durations: a floor above the
  // tolerance makes that solve infeasible, and Ipopt needs hundreds of iterations to say so.
  // Where no floor lies above the tolerance, both orders end with the same bounded solve from
  // min T; a floor found above it is not refuted by that solve in this order.
  if (options_.jerk_bounded_end && !options_.zero_jerk_end) {
    // The free durations reach as far as the search's (an end with a floor lies up to 8 min T
    // out, beyond min T's own upper bound).
    const Scoped<double> reach(duration_upper_, std::max(duration_upper_, longest));
    auto tell = [&](const char* what, const ShiftSolution& s, bool kept) {
      if (!progress) return;
      char line[240];
      std::snprintf(line, sizeof line, "end: %s T = %.6g s  A = %-10.4g  %s, %d iterations, %.2f s%s", what,
                    s.shiftDuration(), s.shiftJerkIntegral(), s.statusName().c_str(), s.total_iterations,
                    s.total_solve_time, kept ? "" : "; the search follows");
      progress(line);
    };
    auto within = [](const ShiftSolution& s, double level) {
      return s.converged() && s.shiftJerkIntegral() <= level * (1.0 + kBoundedEndSlack);
    };
    // The definition of an end bounded at the tolerance, found `how`.
    auto atTolerance = [&](const char* how) {
      char text[300];
      std::snprintf(text, sizeof text,
                    "the shortest shift with its jerk%s at most the tolerance (%.3g, %.0e of the min-T jerk), in one "
                    "jerk-bounded min T%s",
                    whose, tolerance, options_.jerk_tolerance_relative, how);
      return std::string(text);
    };
    // The end bounded at the tolerance, from min T: true where it is the end (or was interrupted).
    ShiftSolution bounded;
    auto boundedAtTolerance = [&] {
      bounded = jerkBoundedMinTimeFrom(tolerance, min_time, kBoundedEndIterations);
      if (bounded.solver.status == ocp::SolveStatus::Interrupted) return true;
      const bool kept = within(bounded, tolerance);
      tell("jerk-bounded min T", bounded, kept);
      if (kept) *definition = atTolerance("");
      return kept;
    };
    // The min-A solves from here on settle as after min T (sync end) in either order.
    settleMinJerkAfter(&min_time);
    if (look_first == FrontEndFirst::AtTolerance && boundedAtTolerance()) return bounded;
    // No room for a floor above min T within the affordable durations: the search says so.
    ShiftSolution floor;
    if (longest > T0 * (1.0 + 2.0 * kFloorInside)) floor = jerkFloor(min_time, longest, kBoundedEndIterations);
    else floor.solver.status = ocp::SolveStatus::InvalidProblem;
    if (floor.solver.status == ocp::SolveStatus::Interrupted) return floor;
    // A floor inside the durations: at the upper bound (to within the barrier's distance from
    // it, up to 4e-6 measured) min A is still falling there; at min T it rises from the start.
    const bool inside = floor.converged() && floor.shiftDuration() < longest * (1.0 - kFloorInside) &&
                        floor.shiftDuration() > T0 * (1.0 + kFloorInside);
    if (inside) {
      // The first bounded solve can also fail for want of iterations: a floor at or below the
      // tolerance is no floor, and the end is then bounded at the tolerance, from the floor's
      // solution (feasible for it).
      const bool above = floor.shiftJerkIntegral() > tolerance;
      // Looking at the floor first, a floor at or below the tolerance is none: the end is then
      // the bounded solve at the tolerance from min T, as in the other order.
      if (!above && look_first == FrontEndFirst::AtFloor && boundedAtTolerance()) return bounded;
      const double level = above ? floor.shiftJerkIntegral() + tolerance : tolerance;
      ShiftSolution end = jerkBoundedMinTimeFrom(level, floor, kBoundedEndIterations);
      if (end.solver.status == ocp::SolveStatus::Interrupted) return end;
      const char* from = "jerk-bounded min T at the floor, from the floor";
      // (At the tolerance, the bounded solve from min T has already failed, in either order.)
      if (!within(end, level) && above) {
        tell(from, end, false);
        end = jerkBoundedMinTimeFrom(level, min_time, kBoundedEndIterations);
        if (end.solver.status == ocp::SolveStatus::Interrupted) return end;
        from = "jerk-bounded min T at the floor, from min T";
      }
      if (within(end, level)) {
        tell(from, end, true);
        if (above) {
          end.at_jerk_floor = true;
          char text[400];
          std::snprintf(text, sizeof text,
                        "min-jerk%s within tolerance of its floor (floor %.3g, the lowest min-jerk value over the "
                        "duration, at %.4g s: more time gains less than the tolerance %.3g, %.0e of the min-T jerk; "
                        "the floor in one min-jerk solve with the duration free, the end in one jerk-bounded min T)",
                        whose, floor.shiftJerkIntegral(), floor.shiftDuration(), tolerance,
                        options_.jerk_tolerance_relative);
          *definition = text;
        } else {
          *definition = atTolerance(" from the min-jerk shift with the duration free");
        }
        return end;
      }
      tell(from, end, false);
    } else {
      tell("min-jerk with the duration free", floor, false);
      if (look_first == FrontEndFirst::AtFloor && boundedAtTolerance()) return bounded;
    }
  }
  double hi = std::min(T0 * 1.05, longest);
  ShiftSolution upper;
  if (hi > T0 && affordable(hi)) upper = solveAt(hi);
  else upper.solver.status = ocp::SolveStatus::InvalidProblem;  // no longer shift can be solved here
  double previous_jerk = min_time.shiftJerkIntegral();
  bool floor_passed = false;
  // A step that fails is a continuation step too long for its start (a long shift from one
  // half as long), not the end of the shifts: it is halved, from the last converged duration,
  // and the widening stops only after kWideningFailures of them. (Going on to double from a
  // failed step starts the next solve farther still from anything converged; on 7-8 at 8.7
  // km/h that solve spent minutes in single MUMPS factorisations.)
  // The floor test compares a doubling with the shift before it. A halved step (after a failure)
  // gains less by being shorter, so there only a rise of min A counts as a floor.
  double increment = hi - T0;
  bool halved = false;
  for (int failures = 0; hi > T0;) {
    if (upper.converged()) {
      previous_jerk = jerk(upper);
      increment = hi - T0;
    } else {
      ++failures;
      increment *= 0.5;
    }
    // A failed step at the limit is retried halved, like any other; a converged one ends it.
    if (failures == kWideningFailures || smooth(upper) || floor_passed ||
        (upper.converged() && hi >= longest * (1.0 - 1e-6)))
      break;
    const double from = tried.empty() ? T0 : tried.back().duration;
    const double next = std::min(from + increment, longest);
    if (!affordable(next) || next <= from) break;
    halved = !upper.converged();
    hi = next;
    upper = solveAt(hi);
    floor_passed = upper.converged() && jerk(upper) > previous_jerk - (halved ? 0.0 : tolerance);
  }
  // The paper's zero-jerk problem only where asked for (ShiftSolveOptions::zero_jerk_end), and
  // never with the shift ending at synchronisation (the settle phase has the fuel alone to hold
  // a = 0, which it cannot in general): the end is otherwise found by bisection.
  const bool try_zero = options_.zero_jerk_end && options_.end == ShiftEnd::Steady;
  ShiftSolution zero;
  if (try_zero) zero = zeroJerk(upper.converged() ? &upper : nearest(hi));
  else zero.solver.status = ocp::SolveStatus::InvalidProblem;
  if (try_zero && smooth(zero) && zero.duration <= hi * (1.0 + 1e-9)) {
    *definition = "zero-jerk";
    return zero;
  }
  // 2. A jerk floor: no duration tried is smooth and min A has levelled off (or risen: on a
  // uniform grid a longer shift has longer intervals). A slipping element carries only a friction
  // torque, and the steady-end shift has no torque phase: where an element's holding reaction at
  // its end of the shift (the off-going's at t = 0, the on-coming's at t_f) has the sign of a
  // motor for its slip, its torque must jump there, and the jerk around that jump stays whatever
  // the duration (docs/model.md §16). The floor is the lowest min A over the
  // duration: the lowest point tried, refined by golden-section search where min A rose on
  // both sides of it; the end is the shortest shift within the tolerance of it.
  double level = tolerance;
  double floor_jerk = 0.0, floor_duration = 0.0;
  const bool has_floor = !smooth(upper) && floor_passed;
  if (has_floor) {
    const auto lowest = std::min_element(tried.begin(), tried.end(), smoother);
    const std::size_t i = static_cast<std::size_t>(lowest - tried.begin());
    double a = i > 0 ? tried[i - 1].duration : T0, b = tried[i].duration;
    const bool interior = i + 1 < tried.size();
    double c = interior ? tried[i + 1].duration : b;
    double fb = jerk(tried[i]);
    const double golden = 0.5 * (3.0 - std::sqrt(5.0));  // 0.382
    for (int step = 0; interior && step < kFloorSearchSteps; ++step) {
      // Probe the larger side of b, at the golden fraction of it.
      const bool right = c - b > b - a;
      const double x = right ? b + golden * (c - b) : b - golden * (b - a);
      const double fx = jerk(solveAt(x));
      if (fx < fb) {
        (right ? a : c) = b;
        b = x;
        fb = fx;
      } else {
        (right ? c : a) = x;
      }
    }
    floor_jerk = fb;
    floor_duration = b;
    level = floor_jerk + tolerance;
  }
  // 3. Bisection over warm-started min-jerk solves for the shortest duration at or below the
  // level, between the longest shift tried above it and the shortest one at or below it.
  const double widest = hi;
  const auto first = std::find_if(tried.begin(), tried.end(), [&](const ShiftSolution& s) { return jerk(s) <= level; });
  const bool found = first != tried.end();
  double lo = found && first != tried.begin() ? std::prev(first)->duration : T0;
  hi = found ? first->duration : 0.0;
  ShiftSolution best;
  if (found) {
    best = *first;
  } else {
    const auto lowest = std::min_element(tried.begin(), tried.end(), smoother);
    best = lowest != tried.end() ? *lowest : min_time;  // the smoothest converged shift tried
  }
  for (int step = 0; found && step < options_.bisection_steps; ++step) {
    const double mid = 0.5 * (lo + hi);
    ShiftSolution trial = solveAt(mid);
    if (jerk(trial) <= level) {
      hi = mid;
      best = std::move(trial);
    } else {
      lo = mid;
    }
  }
  char text[400];
  const char* zero_word = try_zero ? ocp::toString(zero.solver.status)
                         : options_.end == ShiftEnd::Sync ? "not tried with the sync end" : "not tried";
  if (found && has_floor) {
    std::snprintf(text, sizeof text,
                  "min-jerk%s within tolerance of its floor (floor %.3g, the lowest min-jerk value found, at %.4g s: more "
                  "time gains less than the tolerance %.3g, %.0e of the min-T jerk; zero-jerk %s)",
                  whose, floor_jerk, floor_duration, tolerance, options_.jerk_tolerance_relative, zero_word);
  } else if (found) {
    std::snprintf(text, sizeof text, "min-jerk%s below tolerance (%.3g, %.0e of the min-T jerk; zero-jerk %s)", whose,
                  tolerance, options_.jerk_tolerance_relative, zero_word);
  } else {
    // No duration tried brought the jerk below the tolerance, and min A was still falling at
    // the longest one: the front ends at the smoothest shift found, and says so.
    std::snprintf(text, sizeof text,
                  "end not found: the smoothest converged shift of those tried up to %.4g s lasts %.4g s, its jerk%s "
                  "%.3g above the tolerance %.3g (zero-jerk %s)",
                  widest, best.shiftDuration(), whose, best.shiftJerkIntegral(), tolerance, zero_word);
    // The end was not found: this duration is the search's limit, not the shift's.
    if (best.converged()) {
      best.solver.status = ocp::SolveStatus::AtArtificialBound;
      best.message = text;
    }
  }
  *definition = text;
  best.at_jerk_floor = found && has_floor && floor_jerk > tolerance;
  return best;
}

TradeOffFront ShiftOptimizer::tradeOff(int points, const std::function<void(const std::string&)>& progress) {
  TradeOffFront front;
  auto tell = [&](const std::string& what, const ShiftSolution& s) {
    if (!progress || s.solver.status == ocp::SolveStatus::Interrupted) return;
    char line[200];
    std::snprintf(line, sizeof line, "%-10s T = %.5f s  sync %.5f s  A = %-10.4g  %s %s, %d iterations, %.2f s",
                  what.c_str(), s.shiftDuration(), s.sync_time, s.jerk_integral, toString(s.objective),
                  ocp::toString(s.solver.status), s.solver.iterations, s.solver.wall_time);
    progress(line);
  };
  front.min_time = minTime();
  tell("min T", front.min_time);
  if (!front.min_time.converged()) return front;
  ShiftSolution end = endOfFront(front.min_time, &front.end_definition, progress);
  // Every point of the front a min-A shift: the end found as a jerk-bounded min T is solved
  // again as min A at its duration (one warm solve). With the sync end this also gives it the
  // front's settle horizon, over which the other points minimise their jerk too (their A
  // includes the settle phase's, which the bounded min T does not minimise).
  if (end.converged() && end.objective == ShiftObjective::JerkBoundedMinTime) {
    ShiftSolution at_end = minJerk(end.duration, &end);
    at_end.at_jerk_floor = end.at_jerk_floor;
    if (at_end.converged()) end = std::move(at_end);
  }
  tell("end", end);
  const double T0 = front.min_time.shiftDuration(), T1 = end.shiftDuration();
  front.points.push_back(front.min_time);
  const ShiftSolution* previous = &front.min_time;
  for (int i = 1; i + 1 < points; ++i) {
    const double T = T0 + (T1 - T0) * i / (points - 1);
    front.points.push_back(minJerk(T, previous));
    previous = &front.points.back();
    tell("point " + std::to_string(i), front.points.back());
  }
  front.points.push_back(end);
  front.complete = std::all_of(front.points.begin(), front.points.end(), [](const ShiftSolution& s) { return s.converged(); });
  // The knee (trade_off_knee.hpp). Its top, min T's jerk, is not mesh-converged (README, "Mesh
  // convergence"); the point it picks did not move between N = 50 and 100 on the reference shifts.
  std::vector<double> durations, jerks;
  for (const ShiftSolution& p : front.points) {
    durations.push_back(p.shiftDuration());
    jerks.push_back(p.jerk_integral);
  }
  front.compromise = frontKnee(durations, jerks);
  return front;
}

void ShiftOptimizer::evaluate(ShiftSolution& solution, Transcription& transcription) const {
  const PowertrainDynamics& m = problem_.model();
  const ocp::GridTrajectory& g = solution.grid;
  const bool settles = solution.settle_grid.U.cols() > 0;
  const int s = m.state().s;
  const OutputLayout& out = m.outputs();
  solution.duration = g.t_final;
  solution.jerk_integral = solution.settle_jerk_integral = 0.0;
  solution.dissipated_energy.assign(s, 0.0);
  solution.peak_reaction.assign(out.L, 0.0);
  solution.settle_peak_reaction.assign(settles ? problem_.targetModel().outputs().L : 0, 0.0);
  SampledTrajectory& tr = solution.trajectory;
  const int N0 = static_cast<int>(g.U.cols()), M0 = solution.substeps;
  const int N1 = static_cast<int>(solution.settle_grid.U.cols()), M1 = solution.settle_substeps;
  const int samples = N0 * M0 + (settles ? N1 * M1 : 0) + 1;
  tr.t.assign(samples, 0.0);
  tr.x.resize(m.nx(), samples);
  tr.u.resize(m.nu(), samples);
  tr.y.resize(m.ny(), samples);
  PowertrainDynamicsData data = m.createData();
  int sample = 0;
  // The NLP's own RK4 steps, phase by phase (MultipleShooting::visitSteps), with quadratures
  // of jerk² and of each element's power by the steps' weights; `record` stores a sample in the
  // inertia phase's layout.
  auto integrate = [&](ocp::MultipleShooting& phase, const Eigen::Ref<const Eigen::VectorXd>& w,
                       const PowertrainDynamics& model, const ocp::GridTrajectory& grid, double t0,
                       const std::function<void(double, const Eigen::VectorXd&, const Eigen::VectorXd&)>& record,
                       bool last) {
    const int nx = model.nx(), N = static_cast<int>(grid.U.cols());
    const int jerk = nx + model.outputs().jerk();
    const bool powers = &model == &m;  // the settle phase has no slipping element
    double jerk_integral = 0.0;
    Eigen::VectorXd u(model.nu());
    phase.visitSteps(w, [&](const ocp::MultipleShooting::Step& step) {
      u = step.u;
      record(t0 + step.t, *step.x, u);
      for (int i = 0; i < 4; ++i) {
        const Eigen::VectorXd& h = *step.h[i];
        const double weight = step.length * step.kWeights[i];
        jerk_integral += weight * h[jerk] * h[jerk];
        if (powers)
          for (int k = 0; k < s; ++k) solution.dissipated_energy[k] += weight * h[nx + model.outputs().dissipatedPower(k)];
      }
    });
    if (last) record(t0 + grid.t_final, grid.X.col(N), grid.U.col(N - 1));
    solution.jerk_integral += jerk_integral;
    if (!powers) solution.settle_jerk_integral += jerk_integral;
  };
  auto store = [&](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
    m.calc(data, x, u, TableBounds::Extend);
    tr.t[sample] = t;
    tr.x.col(sample) = x;
    tr.u.col(sample) = u;
    tr.y.col(sample) = data.values.tail(m.ny());
    for (int l = 0; l < out.L; ++l)
      solution.peak_reaction[l] = std::max(solution.peak_reaction[l], std::abs(tr.y(out.reactionTorque(l), sample)));
    ++sample;
  };
  const Eigen::VectorXd& w = solution.solver.primal;
  if (transcription.single) {
    integrate(*transcription.single, w, m, g, 0.0, store, true);
  } else {
    ocp::MultiPhaseShooting& multi = *transcription.multi;
    integrate(multi.phase(0), w.segment(multi.stateIndex(0, 0), multi.phase(0).numVariables()), m, g, 0.0, store,
              !settles);
  }
  if (settles) {
    // The target gear's samples in the inertia phase's layout: its state from the body speeds,
    // the off-going torques zero (released) and the on-coming ones their holding torques.
    const PowertrainDynamics& target = problem_.targetModel();
    PowertrainDynamicsData gear = target.createData();
    const int n_off = static_cast<int>(problem_.shift().off_going.size());
    auto store_settle = [&](double t, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
      target.calc(gear, x, u, TableBounds::Extend);
      Eigen::VectorXd us = Eigen::VectorXd::Zero(m.nu());
      us[0] = u[0];
      for (int l = 0; l < target.outputs().L; ++l) {
        const double reaction = gear.values[target.nx() + target.outputs().reactionTorque(l)];
        solution.settle_peak_reaction[l] = std::max(solution.settle_peak_reaction[l], std::abs(reaction));
        for (int k = n_off; k < s; ++k)
          if (target.locked()[l] == m.slipping()[k]) us[1 + k] = reaction;
      }
      store(t, problem_.shiftState(x), us);
    };
    ocp::MultiPhaseShooting& multi = *transcription.multi;
    integrate(multi.phase(1), w.segment(multi.stateIndex(1, 0), multi.phase(1).numVariables()), target,
              solution.settle_grid, g.t_final, store_settle, true);
  }
  solution.loads = shiftLoads(m, tr);
  solution.settling_time = g.t_final + (settles ? solution.settle_grid.t_final : 0.0);
  solution.sync_time = settles ? g.t_final : synchronisationTime(tr, m, static_cast<int>(problem_.shift().off_going.size()));
  replay(solution);
}

bool ShiftSolution::outputsFinite() const {
  return solver.status == ocp::SolveStatus::Interrupted ||
         (std::isfinite(duration) && std::isfinite(jerk_integral) && trajectory.x.allFinite() &&
          trajectory.u.allFinite() && trajectory.y.allFinite());
}

double ShiftSolution::worstNegativeDissipationFraction() const {
  double worst = 0.0;
  for (std::size_t k = 0; k < replay_negative_dissipation.size() && k < dissipated_energy.size(); ++k)
    worst = std::max(worst, -replay_negative_dissipation[k] / std::max(dissipated_energy[k], 1e-300));
  return worst;
}

SimulationResult ShiftOptimizer::replaySimulation(const ShiftSolution& solution) const {
  return replayGrid(problem_, solution.grid);
}

void ShiftOptimizer::replay(ShiftSolution& solution) const {
  GridReplay replay = replayAgainstNodes(problem_, solution.grid);
  solution.replay_negative_dissipation = std::move(replay.negative_dissipation);
  solution.replay_state_error = replay.state_error;
  solution.replay_message = std::move(replay.message);
}

double ShiftOptimizer::synchronisationTime(const SampledTrajectory& tr, const PowertrainDynamics& m, int off_going) {
  const OutputLayout& out = m.outputs();
  const int samples = static_cast<int>(tr.t.size());
  double sync = 0.0;
  for (int k = off_going; k < m.state().s; ++k) {
    const auto slip = tr.y.row(out.slip(k));
    const double band = ShiftSolution::kSyncSlipFraction * std::abs(slip[0]);
    // The last sample outside the band; the slip enters it for good between that sample and the next.
    int last = -1;
    for (int i = samples - 1; i >= 0; --i)
      if (std::abs(slip[i]) > band) {
        last = i;
        break;
      }
    double t = 0.0;
    if (last >= 0 && last + 1 < samples) {
      const double a = std::abs(slip[last]) - band, b = std::abs(slip[last + 1]) - band;  // a > 0 >= b
      t = tr.t[last] + (tr.t[last + 1] - tr.t[last]) * a / (a - b);
    } else if (last + 1 >= samples) {
      t = tr.t.back();
    }
    sync = std::max(sync, t);
  }
  return sync;
}

}  // namespace atshift
