#include "atshift/optimization/shift_solution.hpp"

#include <algorithm>
#include <cmath>

namespace atshift {

std::optional<Eigen::VectorXd> endStateInTargetGear(const ShiftProblem& problem, const ShiftSolution& s) {
  if (s.settle_grid.X.cols() > 0) return Eigen::VectorXd(s.settle_grid.X.col(s.settle_grid.X.cols() - 1));
  if (s.grid.X.cols() > 0) return problem.targetState(s.grid.X.col(s.grid.X.cols() - 1));
  return std::nullopt;
}

bool ShiftSolution::outputsFinite() const {
  return solver.status == ocp::SolveStatus::Interrupted ||
         (std::isfinite(duration) && std::isfinite(jerk_integral) && trajectory.x.allFinite() &&
          trajectory.u.allFinite() && trajectory.y.allFinite());
}

double worstNegativeDissipationFraction(const std::vector<double>& negative, const std::vector<double>& energy) {
  double worst = 0.0;
  for (std::size_t k = 0; k < negative.size() && k < energy.size(); ++k)
    worst = std::max(worst, -negative[k] / std::max(energy[k], 1e-300));
  return worst;
}

double ShiftSolution::worstNegativeDissipationFraction() const {
  return atshift::worstNegativeDissipationFraction(replay_negative_dissipation, dissipated_energy);
}

}  // namespace atshift
