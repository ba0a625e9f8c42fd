#include "atshift/optimization/trade_off_front.hpp"

#include <algorithm>
#include <cstdio>

#include "atshift/optimization/front_end_search.hpp"
#include "atshift/optimization/min_time_ladder.hpp"
#include "atshift/optimization/objective_solves.hpp"
#include "atshift/optimization/trade_off_knee.hpp"

namespace atshift {

TradeOffFront tradeOffFront(ShiftSolver& solver, int points, const std::function<void(const std::string&)>& progress) {
  TradeOffFront front;
  auto tell = [&](const std::string& what, const ShiftSolution& s) {
    if (!progress || s.solver.status == ocp::SolveStatus::Interrupted) return;
    char line[200];
    std::snprintf(line, sizeof line, "%-10s T = %.5f s  sync %.5f s  A = %-10.4g  %s %s, %d iterations, %.2f s",
                  what.c_str(), s.shiftDuration(), s.sync_time, s.jerk_integral, toString(s.objective),
                  ocp::toString(s.solver.status), s.solver.iterations, s.solver.wall_time);
    progress(line);
  };
  front.min_time = minTimeLadder(solver, nullptr);
  tell("min T", front.min_time);
  if (!front.min_time.converged()) return front;
  ShiftSolution end = endOfFrontFrom(solver, front.min_time, &front.end_definition, progress, FrontEndFirst::AtTolerance);
  // Every point of the front a min-A shift: the end found as a jerk-bounded min T is solved
  // again as min A at its duration (one warm solve). With the sync end this also gives it the
  // front's settle horizon, over which the other points minimise their jerk too (their A
  // includes the settle phase's, which the bounded min T does not minimise).
  if (end.converged() && end.objective == ShiftObjective::JerkBoundedMinTime) {
    ShiftSolution at_end = minJerkAt(solver, end.duration, &end, solver.options().ipopt.max_iterations);
    at_end.at_jerk_floor = end.at_jerk_floor;
    if (at_end.converged()) end = std::move(at_end);
  }
  tell("end", end);
  const double T0 = front.min_time.shiftDuration(), T1 = end.shiftDuration();
  front.points.push_back(front.min_time);
  const ShiftSolution* previous = &front.min_time;
  for (int i = 1; i + 1 < points; ++i) {
    const double T = T0 + (T1 - T0) * i / (points - 1);
    front.points.push_back(minJerkAt(solver, T, previous, solver.options().ipopt.max_iterations));
    previous = &front.points.back();
    tell("point " + std::to_string(i), front.points.back());
  }
  front.points.push_back(end);
  front.complete = std::all_of(front.points.begin(), front.points.end(), [](const ShiftSolution& s) { return s.converged(); });
  // The knee (trade_off_knee.hpp).
  std::vector<double> durations, jerks;
  for (const ShiftSolution& p : front.points) {
    durations.push_back(p.shiftDuration());
    jerks.push_back(p.jerk_integral);
  }
  front.compromise = frontKnee(durations, jerks);
  return front;
}

}  // namespace atshift
