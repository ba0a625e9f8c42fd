#pragma once
// The generic OCP layer's toy problem with known answers: the double integrator with drag
// (support/toy_stages.hpp, as is the nonlinear end condition) between two rests, and a
// straight-line guess (tests/ocp: multiple shooting, the minimum-violation problem, the options
// file).
#include <memory>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "atshift/ocp/ocp_problem.hpp"
#include "support/toy_stages.hpp"

namespace atshift::testing {

using ocp::GridTrajectory;
using ocp::kInfinity;
using ocp::OcpProblem;

inline OcpProblem doubleIntegratorProblem(double drag, double distance, double u_max) {
  OcpProblem p;
  p.stage = std::make_shared<DoubleIntegrator>(drag);
  p.x_lower = Eigen::Vector2d(-kInfinity, -kInfinity);
  p.x_upper = Eigen::Vector2d(kInfinity, kInfinity);
  p.u_lower = Eigen::VectorXd::Constant(1, -u_max);
  p.u_upper = Eigen::VectorXd::Constant(1, u_max);
  p.x_initial = Eigen::Vector2d(0.0, 0.0);
  p.x_final = Eigen::Vector2d(distance, 0.0);
  return p;
}

inline GridTrajectory straightGuess(int N, double distance, double t_f) {
  GridTrajectory g;
  g.X = Eigen::MatrixXd::Zero(2, N + 1);
  for (int k = 0; k <= N; ++k) g.X(0, k) = distance * k / N;
  g.X.row(1).setConstant(distance / t_f);
  g.U = Eigen::MatrixXd::Zero(1, N);
  g.t_final = t_f;
  return g;
}

/// Min T of the double integrator without drag over a distance of 1 with |a| <= 1 (bang-bang:
/// t = 2) on N intervals of 2 RK4 steps, from rest with a duration of 3, solved with `options`.
inline ocp::SolverResult solveDoubleIntegratorMinimumTime(const ocp::IpoptOptions& options, int N) {
  OcpProblem p = doubleIntegratorProblem(0.0, 1.0, 1.0);
  p.time_weight = 1.0;
  p.t_final_lower = 0.1;
  p.t_final_upper = 10.0;
  ocp::MultipleShooting nlp(p, {N, 2});
  GridTrajectory guess;
  guess.X = Eigen::MatrixXd::Zero(2, N + 1);
  guess.U = Eigen::MatrixXd::Zero(1, N);
  guess.t_final = 3.0;
  return ocp::solveWithIpopt(nlp, nlp.pack(guess), options);
}

}  // namespace atshift::testing
