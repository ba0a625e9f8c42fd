#include "atshift/optimization/continuation_ladder.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "atshift/core/format_number.hpp"
#include "atshift/optimization/continuation_start.hpp"
#include "atshift/powertrain/operating_point.hpp"

namespace atshift {

bool worthAContinuation(const ShiftSolution& min_time) {
  if (min_time.converged() || min_time.not_representable) return false;
  switch (min_time.solver.status) {
    case ocp::SolveStatus::Infeasible:   // with evidence: the verdict is proved
    case ocp::SolveStatus::Interrupted:  // the user asked it to stop
    case ocp::SolveStatus::MaximumTime:  // the budget is spent
      return false;
    default:
      return true;
  }
}

double ContinuationLadder::nextSpeed(double reached, double to, double step) {
  return std::abs(to - reached) <= std::abs(step) * (1.0 + 1e-9) ? to : reached + step;
}

namespace {

/// What the continuation's solves cost, added to the failed min T's totals in the result.
struct Cost {
  int attempts = 0, iterations = 0;
  double wall = 0.0, cpu = 0.0;
  void add(const ShiftSolution& s) {
    attempts += s.attempts;
    iterations += s.total_iterations;
    wall += s.total_solve_time;
    cpu += s.total_cpu_time;
  }
};

std::string speedText(double v) { return formatNumber(v); }

}  // namespace

ShiftSolution ContinuationLadder::solve(const ShiftProblem& problem, const ShiftSolveOptions& options, ShiftSolution failed,
                                        const ProblemAtSpeed& at_speed, double* from_speed) {
  if (from_speed) *from_speed = std::numeric_limits<double>::quiet_NaN();
  const ProblemAtSpeed make = at_speed ? at_speed : [&problem](double speed) {
    ShiftProblem p(problem.powertrain(), problem.shift(), speed, problem.gradePercent(), problem.pedal());
    if (problem.settleHorizonGiven()) p = p.withSettleHorizon(problem.settleHorizon());
    return p;
  };
  const double v = problem.speedKmh();
  const std::string from_nothing = std::string("min T from nothing: ") + failed.statusName() +
                                   formatMessage(" after %.0f attempt", failed.attempts) + (failed.attempts == 1 ? "" : "s");
  Cost cost;
  // The whole result within one budget: each solve gets what the solves before it left.
  const double budget = options.time_budget;
  const auto left = [&] { return budget - failed.total_cpu_time - cost.cpu; };
  const auto spent = [&] { return budget > 0.0 && left() <= 0.0; };
  const auto withWhatIsLeft = [&] {
    ShiftSolveOptions o = options;
    if (budget > 0.0) o.time_budget = left();
    return o;
  };
  // The failed result, every solve of the continuation counted, and why it found nothing.
  const auto givingUp = [&](ocp::SolveStatus status, const std::string& why) {
    failed.attempts += cost.attempts;
    failed.total_iterations += cost.iterations;
    failed.total_solve_time += cost.wall;
    failed.total_cpu_time += cost.cpu;
    failed.solver.status = status;
    failed.message += (failed.message.empty() ? "" : "; ") + why;
    return std::move(failed);
  };
  const auto budgetText = [&] { return formatMessage("the time budget of %.4g s ran out", budget); };

  // An easier cell: the first speed of kSpeedFactors whose min T converges from nothing.
  std::optional<ShiftProblem> at;
  ShiftSolution last;
  std::string tried;
  for (double factor : kSpeedFactors) {
    if (spent()) return givingUp(ocp::SolveStatus::MaximumTime, budgetText() + " before an easier cell converged");
    std::optional<ShiftProblem> p;
    try {
      p.emplace(make(v * factor));
    } catch (const NoSteadyOperatingPoint&) {
      continue;  // no end points there: not a cell of this shift
    } catch (const LoadLimitBelowEnd&) {
      continue;  // no shift of that cell meets the limits
    }
    ShiftSolution s = ShiftOptimizer(*p, withWhatIsLeft()).minTime();
    cost.add(s);
    if (s.solver.status == ocp::SolveStatus::Interrupted)
      return givingUp(ocp::SolveStatus::Interrupted, "interrupted during the continuation");
    if (s.converged()) {
      at = std::move(p);
      last = std::move(s);
      break;
    }
    tried += (tried.empty() ? "" : ", ") + speedText(v * factor);
  }
  if (!at)
    return givingUp(failed.solver.status,
                    "no continuation: min T did not converge from nothing at " + (tried.empty() ? "no other speed" : tried) +
                        " km/h either");

  // The march back, each step from the last converged cell: the whole way first, the step halved
  // where it does not converge.
  const double start_speed = at->speedKmh();
  double reached = start_speed, step = v - start_speed;
  int steps = 0, halvings = 0;
  for (;;) {
    if (spent())
      return givingUp(ocp::SolveStatus::MaximumTime, budgetText() + " during the continuation from " + speedText(start_speed) +
                                                         " km/h, at " + speedText(reached) + " km/h");
    const double next = nextSpeed(reached, v, step);
    const bool last_step = next == v;
    std::optional<ShiftProblem> p;
    if (last_step) {
      p.emplace(problem);
    } else {
      try {
        p.emplace(make(next));
      } catch (const NoSteadyOperatingPoint&) {
      } catch (const LoadLimitBelowEnd&) {
      }
    }
    ShiftSolution s;
    if (p) {
      s = ShiftOptimizer(*p, withWhatIsLeft()).minTimeFrom(continuationStart(*at, last, *p), kStepIterations);
      cost.add(s);
      if (s.solver.status == ocp::SolveStatus::Interrupted)
        return givingUp(ocp::SolveStatus::Interrupted, "interrupted during the continuation");
    }
    if (p && s.converged()) {
      ++steps;
      if (last_step) {
        s.attempts = failed.attempts + cost.attempts;
        s.total_iterations = failed.total_iterations + cost.iterations;
        s.total_solve_time = failed.total_solve_time + cost.wall;
        s.total_cpu_time = failed.total_cpu_time + cost.cpu;
        s.message = "from " + speedText(start_speed) + " km/h by continuation in " + std::to_string(steps) +
                    (steps == 1 ? " step" : " steps") + " (" + from_nothing + ")" +
                    (s.message.empty() ? "" : "; " + s.message);
        if (from_speed) *from_speed = start_speed;
        return s;
      }
      at = std::move(p);
      last = std::move(s);
      reached = next;
      continue;
    }
    if (++halvings > kMaxHalvings)
      return givingUp(failed.solver.status,
                      "the continuation from " + speedText(start_speed) + " km/h (min T converged there) stopped at " +
                          speedText(reached) + " km/h: no step to " + speedText(next) + " km/h converged, the step halved " +
                          std::to_string(kMaxHalvings) + " times");
    step /= 2.0;
  }
}

ShiftSolution minTimeWithContinuation(ShiftOptimizer& optimizer, const ProblemAtSpeed& at_speed, double* from_speed) {
  if (from_speed) *from_speed = std::numeric_limits<double>::quiet_NaN();
  ShiftSolution s = optimizer.minTime();
  if (!worthAContinuation(s)) return s;
  return ContinuationLadder::solve(optimizer.problem(), optimizer.options(), std::move(s), at_speed, from_speed);
}

}  // namespace atshift
