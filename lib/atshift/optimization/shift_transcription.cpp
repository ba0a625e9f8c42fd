#include "atshift/optimization/shift_transcription.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace atshift {

ShiftTranscription transcribeShift(const ShiftProblem& problem, const ShiftSolveOptions& options,
                                   const ShiftPosing& posing, ShiftObjective objective, double duration, double longest,
                                   int substeps) {
  ShiftTranscription t;
  const ocp::MultipleShootingOptions inertia{options.intervals, substeps};
  if (posing.end == ShiftEnd::Steady) {
    t.single = std::make_unique<ocp::MultipleShooting>(
        posing.free_slip_directions ? problem.ocpWithFreeSlipDirections(objective, duration, longest, posing.jerk_bound)
                                    : problem.ocp(objective, duration, longest, posing.jerk_bound),
        inertia);
    return t;
  }
  const int N1 = options.settle_intervals;
  // The settle phase's steps resolve the fastest mode up to three settle horizons; a free
  // settle duration is capped there (a solution on the cap is reported as such).
  const double settle = std::max(problem.settleHorizon(), posing.settle_for_min_jerk);
  const int M1 = options.substeps > 0
                     ? options.substeps
                     : std::max(ShiftSolveOptions::kMinimumSubsteps,
                                static_cast<int>(std::ceil(3.0 * settle / (N1 * problem.largestSafeStep(3.0 * settle)))));
  ocp::MultiPhaseProblem p = problem.syncEnded(objective, duration, longest, inertia, {N1, M1}, posing.settle_for_min_jerk,
                                               posing.settle_time_weight, posing.jerk_bound);
  ocp::OcpProblem& second = p.phases[1].problem;
  if (second.freeFinalTime()) second.t_final_upper = std::min(second.t_final_upper, problem.longestResolvedDuration(N1 * M1));
  const double safe = problem.largestSafeStep(second.t_final_upper);
  if (!second.freeFinalTime() && second.t_final_upper / (N1 * M1) > safe * (1.0 + 1e-12))
    throw UnsafeStepError("the settle phase's RK4 step exceeds the largest safe step " + std::to_string(safe) + " s");
  t.multi = std::make_unique<ocp::MultiPhaseShooting>(std::move(p));
  return t;
}

ocp::MultiPhaseLayout shiftLayout(const ShiftProblem& problem, const ShiftSolveOptions& options, ShiftEnd end) {
  const ocp::ShootingLayout inertia{problem.model().nx(), problem.model().nu(), options.intervals};
  if (end == ShiftEnd::Steady) return ocp::MultiPhaseLayout({inertia});
  const PowertrainDynamics& target = problem.targetModel();
  return ocp::MultiPhaseLayout({inertia, {target.nx(), target.nu(), options.settle_intervals}});
}

void unpackShift(const ocp::MultiPhaseLayout& layout, const Eigen::VectorXd& w, ShiftSolution& solution) {
  std::vector<ocp::GridTrajectory> grids = layout.unpack(w);
  solution.grid = std::move(grids[0]);
  solution.settle_grid = grids.size() > 1 ? std::move(grids[1]) : ocp::GridTrajectory{};
}

}  // namespace atshift
