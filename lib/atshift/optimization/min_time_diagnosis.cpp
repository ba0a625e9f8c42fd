#include "atshift/optimization/min_time_diagnosis.hpp"

#include <algorithm>
#include <cmath>

#include "atshift/core/format_number.hpp"
#include "atshift/ocp/elastic_nlp.hpp"
#include "atshift/optimization/infeasibility_verdict.hpp"
#include "atshift/optimization/min_time_ladder.hpp"
#include "atshift/optimization/shift_transcription.hpp"

namespace atshift {
namespace {
/// The minimum-violation problem: at most kVerdictIterations; its durations start at
/// kVerdictReach times the time scale's bound and widen by kVerdictGrowth at most kVerdictRounds
/// times (where its least violation sits on their bound); a violation below kViolationTolerance
/// is none; a verdict names the kViolationsNamed largest.
constexpr int kVerdictIterations = 1000;
constexpr double kVerdictReach = 3.0, kVerdictGrowth = 3.0;
constexpr int kVerdictRounds = 3;
constexpr double kViolationTolerance = 1e-5;
constexpr std::size_t kViolationsNamed = 3;
}  // namespace

void judgeLocalInfeasibility(ShiftSolver& solver, ShiftSolution& failed, int& attempts) {
  const ShiftProblem& problem = solver.problem();
  const ShiftSolveOptions& options = solver.options();
  // Ipopt's local infeasibility found no feasible point; whether there is one, the minimum-
  // violation problem tells (ocp/elastic_nlp.hpp): the shift's limits, capacities and end
  // relaxed under an l1 penalty, the dynamics kept. Its durations start past the time scale's
  // bound (an artificial one, which near converter stall lies far below the shift) and widen
  // while its least violation sits on their bound: a verdict is never the bound's.
  double longest = std::max(solver.findings().duration_upper, kVerdictReach * problem.durationUpper());
  // From the slowest shift admitted: the l1 problem is not convex, and from the time scale's
  // linear guess it can find a least violation at a very short shift where a slow one is feasible.
  Eigen::VectorXd start = solver.linearStart(longest);
  for (int round = 0;; ++round) {
    longest = std::min(longest, solver.longestForGivenSubsteps());
    const int M = solver.substepsFor(longest);
    ShiftTranscription transcription =
        transcribeShift(problem.withEndFuelBranch(solver.findings().end_fuel), options, solver.posing(),
                        ShiftObjective::MinTime, 0.0, longest, M);
    ocp::IpoptOptions ipopt = options.ipopt;
    ipopt.max_iterations = std::min(ipopt.max_iterations, kVerdictIterations);
    ipopt.max_cpu_time = std::min(ipopt.max_cpu_time, solver.budgetLeft());
    ++attempts;
    const ocp::MinimumViolation least =
        ocp::solveMinimumViolation(*transcription.single, start, ipopt, kViolationTolerance);
    ++solver.spent().solves;
    solver.spent().addRun(least.solver);
    const double t_final = least.w[transcription.single->timeIndex()];
    const bool on_bound = t_final >= longest * (1.0 - 1e-6);
    if (least.feasible()) {
      // A feasible shift exists after all: min T from it, its duration admitted.
      double& upper = solver.findings().duration_upper;
      upper = std::max(upper, t_final * (1.0 + 1e-6));
      ++attempts;
      ShiftSolution again = solver.solve(ShiftObjective::MinTime, 0.0, solver.posing(), least.w, nullptr,
                                         solver.limits(options.ipopt.max_iterations));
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
        named += (i ? "; " : "") + describeViolation(problem, *transcription.single, least.violated[i], t_final);
      failed.message = formatMessage("infeasible: the least violation of the shift's limits (a minimum-violation "
                                     "problem solved to optimality, at %.4g s within durations up to %.4g s) leaves "
                                     "%.0f of them violated: ",
                                     t_final, longest, static_cast<double>(least.violated.size())) +
                       named + (least.violated.size() > shown ? "; ..." : "");
      return;
    }
    const double wider = kVerdictGrowth * longest;
    const bool widen = least.evidence() && on_bound && round + 1 < kVerdictRounds && solver.affordable(wider) &&
                       wider <= solver.longestForGivenSubsteps() && !solver.outOfBudget();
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

void diagnoseSlipDirections(ShiftSolver& solver, ShiftSolution& failed, int& attempts, const Eigen::VectorXd& start) {
  const ShiftSolveOptions& options = solver.options();
  // The friction law alone (tau·slip <= 0) instead of fixed directions: a superset of the
  // shifts of this form. Its optimum, where it keeps every slip on its side, is one of them.
  ++attempts;
  ShiftPosing relaxed_form = solver.posing();
  relaxed_form.free_slip_directions = true;
  const ShiftSolution relaxed = solver.solve(ShiftObjective::MinTime, 0.0, relaxed_form, start, nullptr,
                                             solver.limits(std::min(options.ipopt.max_iterations, kFirstAttemptIterations)));
  if (!relaxed.converged()) return;  // no shift either way: the failure stands
  const std::string changed = slipsAgainstTheirDirections(solver.problem(), relaxed.grid);
  if (changed.empty()) {
    // Feasible here: min T from it.
    ++attempts;
    ShiftSolution again = solver.solve(ShiftObjective::MinTime, 0.0, solver.posing(), relaxed.solver.primal, nullptr,
                                       solver.limits(options.ipopt.max_iterations));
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

std::string slipsAgainstTheirDirections(const ShiftProblem& problem, const ocp::GridTrajectory& g) {
  const PowertrainDynamics& m = problem.model();
  const Gearbox& box = problem.powertrain().gearbox();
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
      wrong = std::max(wrong, -problem.slipSigns()[k] * slip);
    }
    if (wrong > kSlipSignTolerance * std::max(size, 1.0))
      changed += (changed.empty() ? "" : ", ") + box.elements[m.slipping()[k]].name +
                 formatMessage(" (%.3g rad/s against its direction, %.3g at most with it)", wrong, size);
  }
  return changed;
}

}  // namespace atshift
