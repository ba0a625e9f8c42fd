#pragma once
// Solving the shift problems of shift_problem.hpp and the paper's trade-off (its §3), as in
// docs/model.md §16: the entry point of the optimisation layer, one object per problem. Each
// result is one of the strategies below over a ShiftSolver (shift_solver.hpp: one solve, its
// spending and budget, and what earlier solves established):
//
//   minTime()      min t_f, made robust by the ladder of min_time_ladder.hpp
//   minJerk(T)     min ∫(da/dt)² dt at t_f = T (objective_solves.hpp)
//   endOfFront()   the shortest shift without jerk (front_end_search.hpp)
//   tradeOff(K)    min T, the end and min-jerk between them, and the knee (trade_off_front.hpp)
//
// Every solution carries its metrics, computed on the same RK4 grid the NLP uses (shift_metrics.hpp).

#include <functional>
#include <string>

#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/optimization/front_end_search.hpp"
#include "atshift/optimization/shift_problem.hpp"
#include "atshift/optimization/shift_solution.hpp"
#include "atshift/optimization/shift_solve_options.hpp"
#include "atshift/optimization/shift_solver.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift {

class ShiftOptimizer {
 public:
  ShiftOptimizer(const ShiftProblem& problem, ShiftSolveOptions options);

  const ShiftProblem& problem() const { return solver_.problem(); }
  const ShiftSolveOptions& options() const { return solver_.options(); }

  /// min T: from `warm` when given (one solve), otherwise by the ladder of min_time_ladder.hpp.
  ShiftSolution minTime(const ShiftSolution* warm = nullptr);
  /// min T in one solve of at most `max_iterations` (and the options' limit) from `start`: a
  /// solution's grids, such as a neighbouring problem's min T moved onto this one's ends
  /// (continuation_start.hpp), a map's continuation along the speeds (objective_solves.hpp).
  ShiftSolution minTimeFrom(const ShiftSolution& start, int max_iterations);
  /// min T of the steady end in two stages (ShiftSolution::in_two_stages): the sync end's two
  /// phases, the settle phase's duration weighed like the synchronisation time, so that min T
  /// minimises the time to the steady point; one solve from `sync_ended`, a converged min T of
  /// an optimizer like this one with ShiftEnd::Sync (the same grids). minTime's last form, where
  /// the one-phase form finds no shift (docs/model.md §17). Throws std::invalid_argument when
  /// this optimizer ends at synchronisation, when a power-off pedal shift's engine is free at the
  /// end (no steady point), or when `sync_ended` is not on this optimizer's grids.
  ShiftSolution minTimeInTwoStages(const ShiftSolution& sync_ended);
  ShiftSolution minJerk(double duration, const ShiftSolution* warm = nullptr);
  ShiftSolution zeroJerk(const ShiftSolution* warm = nullptr);
  /// The shortest shift whose jerk integral (the shift's own, shiftJerkIntegral) is at most
  /// `jerk_bound` (> 0), in one solve: min T with the integral bounded
  /// (ShiftObjective::JerkBoundedMinTime), from `start` (for instance a neighbouring problem's
  /// end of the front moved onto this one's ends, continuation_start.hpp), at most
  /// `max_iterations`. Where the bound is active this is the duration endOfFront's bisection
  /// brackets between min-jerk solves (min A falls with the duration), found to the solver's
  /// tolerance instead of to the bracket's width; a map's end of the front along its speeds.
  ShiftSolution jerkBoundedMinTimeFrom(double jerk_bound, const ShiftSolution& start, int max_iterations);
  /// The jerk floor: min ∫(da/dt)² dt with the duration free from `shortest`'s duration (a min T)
  /// to `longest` (ShiftObjective::JerkFloor), in one solve of at most `max_iterations`, from
  /// `shortest` stretched to twice its duration (or `longest`). A solution on either bound is
  /// reported as at an artificial bound: min A still falling at `longest`, or rising from the
  /// start. Where no duration brings the jerk below the tolerance, endOfFront's end lies within
  /// the tolerance of this value (docs/model.md §16).
  ShiftSolution jerkFloor(const ShiftSolution& shortest, double longest, int max_iterations);
  /// The end of the front and how it was defined; `progress` is told each min-jerk solve of the search.
  /// `first`: FrontEndFirst::AtFloor starts with the jerk floor, where a neighbouring problem's end
  /// lay at one (ShiftSolution::at_jerk_floor): the jerk-bounded min T at the tolerance, which a
  /// floor makes infeasible, is then solved only where no floor is found above the tolerance, and
  /// the end is then the same as in the other order.
  ShiftSolution endOfFront(const ShiftSolution& min_time, std::string* definition,
                           const std::function<void(const std::string&)>& progress = {},
                           FrontEndFirst first = FrontEndFirst::AtTolerance);
  /// `points` >= 3; `progress` is told each point as it is solved.
  TradeOffFront tradeOff(int points, const std::function<void(const std::string&)>& progress = {});

  /// The grid trajectory `coarse` on `intervals` intervals (ocp::resampleGrid).
  static ocp::GridTrajectory resample(const ocp::GridTrajectory& coarse, int intervals);
  /// min_time_diagnosis.hpp's slipsAgainstTheirDirections on this problem.
  std::string slipsAgainstTheirDirections(const ocp::GridTrajectory& grid) const;
  /// The replay of ShiftSolution::replay_negative_dissipation (shift_metrics.hpp).
  void replay(ShiftSolution& solution) const;
  /// The simulator's run behind it: the grid's controls as prescribed torques (zero-order hold)
  /// from the start point, adaptive Dormand–Prince with steps ending at every node, tolerance
  /// 1e-10, no lock at synchronisation. Throws what simulate() throws (a table left).
  SimulationResult replaySimulation(const ShiftSolution& solution) const;
  /// shift_metrics.hpp's synchronisationTime.
  static double synchronisationTime(const SampledTrajectory& trajectory, const PowertrainDynamics& model, int off_going);

 private:
  ShiftSolver solver_;
};

}  // namespace atshift
