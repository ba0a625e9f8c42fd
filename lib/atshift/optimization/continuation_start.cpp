#include "atshift/optimization/continuation_start.hpp"

#include <stdexcept>

namespace atshift {
namespace {

/// Adds (1 − s)·d_0 + s·d_T to every column of M, column k at s = (k + offset)/n.
void addLinearCorrection(Eigen::MatrixXd& M, const Eigen::VectorXd& d0, const Eigen::VectorXd& dT, double offset, int n) {
  for (Eigen::Index k = 0; k < M.cols(); ++k) {
    const double s = (static_cast<double>(k) + offset) / n;
    M.col(k) += (1.0 - s) * d0 + s * dT;
  }
}

}  // namespace

ShiftSolution continuationStart(const ShiftProblem& from, const ShiftSolution& solution, const ShiftProblem& to) {
  if (from.initialState().size() != to.initialState().size() ||
      from.initialControl().size() != to.initialControl().size() ||
      solution.grid.X.rows() != to.initialState().size() || solution.grid.U.rows() != to.initialControl().size())
    throw std::invalid_argument("continuationStart: the two problems' layouts differ");
  ShiftSolution start;
  start.grid = solution.grid;
  start.settle_grid = solution.settle_grid;
  start.in_two_stages = solution.in_two_stages;
  start.duration = solution.duration;
  const int N = static_cast<int>(start.grid.U.cols());
  const Eigen::VectorXd dx0 = to.initialState() - from.initialState();
  const Eigen::VectorXd dxT = to.finalState() - from.finalState();
  addLinearCorrection(start.grid.X, dx0, dxT, 0.0, N);
  addLinearCorrection(start.grid.U, to.initialControl() - from.initialControl(),
                      to.finalControl() - from.finalControl(), 0.5, N);
  if (start.settle_grid.X.cols() > 0) {
    // The settle phase is the target gear's, from synchronisation to its steady point: moved by
    // the change of that point, the same at every node.
    const Eigen::VectorXd d = to.targetState(to.finalState()) - from.targetState(from.finalState());
    if (d.size() != start.settle_grid.X.rows())
      throw std::invalid_argument("continuationStart: the settle phases' layouts differ");
    start.settle_grid.X.colwise() += d;
  }
  return start;
}

}  // namespace atshift
