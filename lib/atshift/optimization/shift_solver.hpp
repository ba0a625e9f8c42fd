#pragma once
// One solve of a shift problem, and what the solves of one optimizer share (shift_optimizer.hpp):
//
//   solve()    Ipopt on the transcription posed (ShiftPosing) from a start w0: the load limits
//              imposed lazily (solveOnce), the end fuel's other branch where the solution's end
//              holds it, and the RK4 steps M re-chosen from the solution's duration (the step
//              rule, docs/model.md §17); the metrics on the NLP's own steps (shift_metrics.hpp)
//   starts     a solution's grids or the linear guess packed in the layout of the posing's end
//              (shiftLayout: no transcription is built for a start)
//   spending   every Ipopt run's iterations and times, and the time budget of the result being
//              solved (asResult: one result, its totals the difference)
//   findings   what earlier solves established and later ones start from: the upper bound of a
//              free duration once a longer feasible shift is known, the end fuel's branch the
//              last solution holds, the settle horizon min A compares over
// The strategies of min T, the end of the front and the front (min_time_ladder.hpp,
// front_end_search.hpp, trade_off_front.hpp) are functions of a ShiftSolver: each states the
// posing and limits of its solves as values; nothing is flipped for a while.

#include <string>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/optimization/shift_solution.hpp"
#include "atshift/optimization/shift_solve_options.hpp"
#include "atshift/optimization/shift_transcription.hpp"

namespace atshift {

class ShiftSolver {
 public:
  ShiftSolver(const ShiftProblem& problem, ShiftSolveOptions options);

  /// The problem as built (its end fuel on the reference end's branch).
  const ShiftProblem& problem() const { return problem_; }
  const ShiftSolveOptions& options() const { return options_; }

  /// Ipopt's limits and settings of one solve.
  struct Limits {
    int max_iterations = 3000;
    double max_seconds = 1e6;
    std::string mu_strategy;  ///< "" keeps the options'
    /// MUMPS's numerical pivoting; off for min T's second attempt and its restarts
    /// (IpoptOptions::mumps_pivot_tolerance 0, min_time_ladder.cpp).
    bool pivoting = true;
  };
  /// Limits of at most `max_iterations` (and the options' own limit).
  Limits limits(int max_iterations) const;

  /// What the solves so far established (see the header).
  struct Findings {
    double duration_upper = 0.0;
    EndFuel end_fuel = EndFuel::Demand;
    double settle_for_min_jerk = 0.0;
  };
  Findings& findings() { return findings_; }
  const Findings& findings() const { return findings_; }
  /// A solve of this optimizer's end, from the findings.
  ShiftPosing posing() const;
  /// settle_for_min_jerk for the min-A solves from `start` on: the given horizon, or with the
  /// sync end the settle duration of a min T `start`; otherwise as it was.
  void settleMinJerkAfter(const ShiftSolution* start);

  /// One solve (see the header); `duration` fixes MinJerk's and ZeroJerk's t_f and is JerkFloor's
  /// shortest; `warm` (duals of the same structure) warm-starts Ipopt. Throws UnsafeStepError where
  /// a fixed duration's RK4 step would not resolve the fastest mode.
  ShiftSolution solve(ShiftObjective objective, double duration, const ShiftPosing& posing, const Eigen::VectorXd& w0,
                      const ocp::SolverResult* warm, const Limits& limits);

  /// `warm`'s grids (resampled onto this grid) or the linear guess, with the duration `duration`
  /// where > 0, in the layout of `posing.end`. A steady end reached in two stages starts the
  /// one-phase form from its two phases joined.
  Eigen::VectorXd startFrom(const ShiftPosing& posing, const ShiftSolution* warm, double duration) const;
  /// The linear guess of this duration in the layout of the options' end.
  Eigen::VectorXd linearStart(double duration) const;
  /// `inertia` (and `settle`, or the settle guess) packed in the layout of `end`.
  Eigen::VectorXd pack(ShiftEnd end, const ocp::GridTrajectory& inertia, const ocp::GridTrajectory* settle) const;
  /// The duration of a start from nothing: the shift's time scale, or with the sync end a few of
  /// the inertia phase's own.
  double guessDuration(ShiftEnd end) const;
  /// A result without a solve: `w0` on the grid of `end`, the status and why.
  ShiftSolution unsolved(ShiftObjective objective, ShiftEnd end, int substeps, const Eigen::VectorXd& w0,
                         ocp::SolveStatus status, std::string message) const;

  /// M for a shift of this duration (substepsFor of shift_solve_options.hpp).
  int substepsFor(double duration) const { return atshift::substepsFor(problem_, options_, duration); }
  double longestForGivenSubsteps() const { return atshift::longestForGivenSubsteps(problem_, options_); }
  /// The solves the optimizer starts on its own (the homotopy, the growth of the front's end)
  /// stay at durations that need at most kAffordableSubsteps RK4 steps per interval: the
  /// integration and its sensitivities grow with M, and a long shift at a large M costs more
  /// than everything else together while it is only a start or a bracket.
  static constexpr int kAffordableSubsteps = 16;
  bool affordable(double duration) const { return options_.substeps > 0 || substepsFor(duration) <= kAffordableSubsteps; }

  /// ShiftProblem::endFuelProblem at the solution's end state on the end fuel's `branch`.
  std::string endFuelProblem(const ShiftSolution& s, EndFuel branch) const;

  /// What every solve so far cost; a result's totals are the difference (asResult).
  struct Spent {
    int solves = 0;  ///< calls of solve() in which Ipopt ran: a result's attempts
    int runs = 0;    ///< Ipopt's runs (a solve() may run it more than once)
    int iterations = 0;
    double seconds = 0.0;  ///< CPU time (what the budget counts)
    double wall_seconds = 0.0;
    /// One run of Ipopt: its iterations and times.
    void addRun(const ocp::SolverResult& run);
    /// A result solved outside solve() (the stages), one Ipopt run per attempt.
    void addSolves(const ShiftSolution& s);
  };
  Spent& spent() { return spent_; }
  const Spent& spent() const { return spent_; }
  /// `solve` as one result: within one time budget (opened by the outermost result and closed
  /// when it returns or throws; inner results spend from it), with its totals (what every solve
  /// inside it cost) in ShiftSolution::total_iterations, total_solve_time and total_cpu_time.
  template <class Solve>
  ShiftSolution asResult(const Solve& solve);
  /// The CPU seconds left of the current result's budget; infinity without a budget.
  double budgetLeft() const;
  bool outOfBudget() const { return !(budgetLeft() > 0.0); }
  /// The message of a result whose budget ran out.
  std::string budgetSpent() const;

 private:
  ShiftSolution solveOnce(ShiftObjective objective, double duration, int substeps, const ShiftPosing& posing,
                          EndFuel branch, const Eigen::VectorXd& w0, const ocp::SolverResult* warm, const Limits& limits);
  ShiftSolution solveTranscribed(const ShiftProblem& posed, ShiftObjective objective, double duration, int substeps,
                                 const ShiftPosing& posing, const Eigen::VectorXd& w0, const ocp::SolverResult* warm,
                                 const Limits& limits);
  /// The load limits (ShiftProblem::loadLimitId) that `solution` breaks by more than
  /// kLoadRowTolerance at a point where their rows are imposed (a transcription with every row,
  /// evaluated at its primal point), and the first of them named with its time in `first`.
  std::vector<int> loadLimitsBroken(const ShiftProblem& posed, const ShiftSolution& solution, ShiftObjective objective,
                                    double duration, int substeps, const ShiftPosing& posing, std::string* first) const;
  static constexpr double kLoadRowTolerance = 1e-6;
  /// The message and status of a solution whose duration sits on a bound of its transcription.
  void reportArtificialBounds(ShiftSolution& solution, const ShiftTranscription& transcription, int substeps,
                              const ShiftPosing& posing) const;

  const ShiftProblem problem_;  // a copy (cheap: it shares its dynamics)
  const ShiftSolveOptions options_;
  Findings findings_;
  Spent spent_;
  /// spent_.seconds at which the current result's time_budget runs out; < 0 outside a result or
  /// without a budget.
  double budget_end_ = -1.0;
};

template <class Solve>
ShiftSolution ShiftSolver::asResult(const Solve& solve) {
  // The budget closes when the outermost result returns or throws.
  struct Budget {
    ShiftSolver& s;
    bool outer;
    explicit Budget(ShiftSolver& solver) : s(solver), outer(solver.budget_end_ < 0.0) {
      if (outer && s.options_.time_budget > 0.0) s.budget_end_ = s.spent_.seconds + s.options_.time_budget;
    }
    ~Budget() {
      if (outer) s.budget_end_ = -1.0;
    }
    Budget(const Budget&) = delete;
    Budget& operator=(const Budget&) = delete;
  } budget(*this);
  const Spent before = spent_;
  ShiftSolution result = solve();
  result.total_iterations = spent_.iterations - before.iterations;
  result.total_solve_time = spent_.wall_seconds - before.wall_seconds;
  result.total_cpu_time = spent_.seconds - before.seconds;
  return result;
}

/// A result min T's strategies return: converged, or on an artificial bound (reported as such).
inline bool usable(const ShiftSolution& s) {
  return s.converged() || s.solver.status == ocp::SolveStatus::AtArtificialBound;
}

}  // namespace atshift
