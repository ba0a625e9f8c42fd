// The generic OCP layer alone, on problems with known answers, and the NLP's exact
// derivatives against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "support/double_integrator.hpp"
#include "support/nlp_finite_difference.hpp"

namespace atshift::ocp {
namespace {

using testing::doubleIntegratorProblem;
using testing::EndConditions;
using testing::straightGuess;

TEST(MultipleShootingOcp, MinimumTimeDoubleIntegratorIsBangBang) {
  const double d = 2.0, u_max = 1.5;
  OcpProblem p = doubleIntegratorProblem(0.0, d, u_max);
  p.time_weight = 1.0;
  p.t_final_lower = 0.1;
  p.t_final_upper = 20.0;
  const int N = 40;
  MultipleShooting nlp(p, {N, 2});
  const SolverResult r = solveWithIpopt(nlp, nlp.pack(straightGuess(N, d, 3.0)), IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
  const GridTrajectory t = nlp.unpack(r.primal);
  EXPECT_NEAR(t.t_final, 2.0 * std::sqrt(d / u_max), 1e-6);
  // Bang-bang: full acceleration in the first half, full braking in the second.
  for (int k = 0; k < N; ++k) EXPECT_NEAR(t.U(0, k), k < N / 2 ? u_max : -u_max, 1e-4) << "interval " << k;
}

/// From rest at 0 to rest at 3 in minimum time with |a| <= 1 and the speed limit v <= 1.
OcpProblem speedLimitedProblem(bool state_only) {
  OcpProblem p = doubleIntegratorProblem(0.0, 3.0, 1.0);
  p.time_weight = 1.0;
  p.t_final_lower = 0.1;
  p.t_final_upper = 20.0;
  p.path_constraints = {{0, -kInfinity, 1.0, state_only}};
  return p;
}

TEST(MultipleShootingOcp, SpeedLimitedMinimumTimeMatchesClosedFormWithTheLimitOncePerNode) {
  // From rest at 0 to rest at d = 3 with |a| <= 1 and v <= 1: accelerate for 1 s, cruise for
  // 2 s, brake for 1 s; T = d/v_max + v_max/a_max = 4. The switches fall on nodes for N = 40,
  // and between nodes v is linear, so the node constraints hold everywhere: the discrete
  // optimum is the continuous one. h_0 = v depends on the state alone; imposed once per node
  // (state_only) and at the inner RK4 steps, it must give the same optimum as at both ends of
  // every interval.
  double durations[2] = {0.0, 0.0};
  int rows[2] = {0, 0};
  for (const bool state_only : {false, true}) {
    const OcpProblem p = speedLimitedProblem(state_only);
    const int N = 40;
    MultipleShooting nlp(p, {N, 2});
    const SolverResult r = solveWithIpopt(nlp, nlp.pack(straightGuess(N, 3.0, 5.0)), IpoptOptions{});
    ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
    const GridTrajectory t = nlp.unpack(r.primal);
    for (int k = 0; k <= N; ++k) EXPECT_LE(t.X(1, k), 1.0 + 1e-7) << "node " << k;
    durations[state_only] = t.t_final;
    rows[state_only] = nlp.numConstraints();
  }
  EXPECT_NEAR(durations[0], 4.0, 1e-6);
  EXPECT_NEAR(durations[1], 4.0, 1e-6);
  // One row fewer at every interior node, and one more at each inner RK4 stage point (4M − 1 = 7
  // per interval).
  EXPECT_EQ(rows[1] - rows[0], 40 * (4 * 2 - 1) - (40 - 1));
}

TEST(MultipleShootingOcp, StateOnlyConstraintsAreThinnedToEveryStrideThStagePointFromEightSubsteps) {
  // The speed-limited problem above at N = 8 (the switches at 1 s and 3 s fall on nodes): the
  // optimum is the same at M = 12, where the limit is imposed at every third stage point, and
  // the rows per interval are floor((4M − 1)/s) with s = max(1, floor(M/4)): every stage point
  // up to M = 7, then 15 to 21 whatever M.
  const OcpProblem p = speedLimitedProblem(true);
  const int N = 8;
  const int base = MultipleShooting(p, {N, 1}).numConstraints() - N * 3;  // M = 1: 3 inner points
  for (const auto& [M, points] : std::vector<std::pair<int, int>>{{4, 15}, {7, 27}, {8, 15}, {11, 21}, {64, 15}, {71, 16}})
    EXPECT_EQ(MultipleShooting(p, {N, M}).numConstraints(), base + N * points) << "M = " << M;
  MultipleShooting nlp(p, {N, 12});
  const SolverResult r = solveWithIpopt(nlp, nlp.pack(straightGuess(N, 3.0, 5.0)), IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal) << r.solver_message;
  EXPECT_NEAR(nlp.unpack(r.primal).t_final, 4.0, 1e-6);
}

TEST(MultipleShootingOcp, StateOnlyConstraintOnAControlDependentOutputIsRejected) {
  OcpProblem p = doubleIntegratorProblem(0.0, 1.0, 1.0);
  p.path_constraints = {{3, -1.0, 1.0, true}};  // h_3 = v²·a depends on a
  EXPECT_THROW(MultipleShooting(p, {10, 2}), std::invalid_argument);
  p.path_constraints = {{0, -1.0, 1.0, true}};  // h_0 = v does not
  EXPECT_NO_THROW(MultipleShooting(p, {10, 2}));
}

TEST(MultipleShootingOcp, DurationCopiesAreLinkedAndEachIntervalUsesItsOwn) {
  // Copy k of the duration enters interval k's dynamics only, and the links read t_k − t_{k+1}.
  OcpProblem p = doubleIntegratorProblem(0.0, 1.0, 1.0);
  p.t_final_lower = 0.1;
  p.t_final_upper = 5.0;
  const int N = 4;
  MultipleShooting nlp(p, {N, 2});
  GridTrajectory guess = straightGuess(N, 1.0, 1.0);
  guess.U.setConstant(0.5);
  Eigen::VectorXd w = nlp.pack(guess);
  w[nlp.timeIndex(2)] = 2.0;  // only interval 2 is integrated over a longer time
  Eigen::VectorXd g(nlp.numConstraints());
  nlp.constraints(w, g);
  for (int k = 0; k < N; ++k) {
    const double h = (k == 2 ? 2.0 : 1.0) / N;
    // p' = v, v' = a = 0.5: continuity residual of the position is v·h + a·h²/2 − Δp.
    const double expected = 1.0 * h + 0.25 * h * h - 1.0 / N;
    EXPECT_NEAR(g[nlp.continuityRow(k)], expected, 1e-12) << "interval " << k;
    if (k + 1 < N) {
      EXPECT_DOUBLE_EQ(g[nlp.continuityRow(k) + 2], w[nlp.timeIndex(k)] - w[nlp.timeIndex(k + 1)]);
    }
  }
}

TEST(MultipleShootingOcp, FixedTimeMinimumEnergyMatchesClosedForm) {
  // min ∫u² over [0, 1] from (0, 0) to (1, 0): u = 6 − 12t, cost 12. With piecewise-constant
  // controls (RK4 is exact here: the dynamics are polynomial) the discrete optimum is also in
  // closed form: u_k = (6 − 12·t_k)/(1 − 1/N²) at the interval midpoints t_k, cost 12/(1 − 1/N²).
  OcpProblem p = doubleIntegratorProblem(0.0, 1.0, 100.0);
  p.integrand = {{2, 1.0}};
  p.t_final_lower = p.t_final_upper = 1.0;
  const int N = 50;
  MultipleShooting nlp(p, {N, 4});
  const SolverResult r = solveWithIpopt(nlp, nlp.pack(straightGuess(N, 1.0, 1.0)), IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal);
  const GridTrajectory t = nlp.unpack(r.primal);
  const double discrete = 1.0 / (1.0 - 1.0 / (N * N));
  EXPECT_NEAR(r.objective, 12.0 * discrete, 1e-7);
  EXPECT_NEAR(r.objective, 12.0, 12.0 * 2.0 / (N * N));  // and it approaches the continuous optimum
  for (int k = 0; k < N; ++k)
    EXPECT_NEAR(t.U(0, k), (6.0 - 12.0 * (k + 0.5) / N) * discrete, 1e-7) << "interval " << k;
}

TEST(MultipleShootingOcp, MinimumTimeToAFinalConditionMatchesClosedForm) {
  // From rest with |a| <= 1 to the curve p + v² = 1 (v free): full throttle raises p and v
  // together, so it reaches the curve first, at t²/2 + t² = 1, t = sqrt(2/3); RK4 is exact on
  // these polynomial dynamics.
  OcpProblem p = doubleIntegratorProblem(0.0, 0.0, 1.0);
  p.x_final.setConstant(std::numeric_limits<double>::quiet_NaN());
  p.final_conditions = std::make_shared<EndConditions>();
  p.final_lower = Eigen::Vector2d(1.0, -kInfinity);
  p.final_upper = Eigen::Vector2d(1.0, kInfinity);
  p.time_weight = 1.0;
  p.t_final_lower = 0.1;
  p.t_final_upper = 10.0;
  const int N = 20;
  MultipleShooting nlp(p, {N, 2});
  ASSERT_EQ(nlp.numConstraints(), nlp.finalConditionRow() + 2);
  const SolverResult r = solveWithIpopt(nlp, nlp.pack(straightGuess(N, 0.5, 1.0)), IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal);
  const GridTrajectory t = nlp.unpack(r.primal);
  EXPECT_NEAR(t.t_final, std::sqrt(2.0 / 3.0), 1e-7);
  EXPECT_NEAR(t.X(0, N) + t.X(1, N) * t.X(1, N), 1.0, 1e-9);
  EXPECT_NEAR(t.X(1, N), std::sqrt(2.0 / 3.0), 1e-6);
}

TEST(MultipleShootingOcp, MinimumTimeWithItsEnergyBoundedMatchesClosedForm) {
  // The ε-constraint form: min t_f from (0, 0) to (1, 0) with ∫u² <= E. At a fixed T the least
  // energy is 12/(T³(1 − 1/N²)) (FixedTimeMinimumEnergyMatchesClosedForm, scaled in time), so
  // the bound is active at T = (12/(E(1 − 1/N²)))^(1/3); with E = 1.5, T = 2 on the continuum.
  OcpProblem p = doubleIntegratorProblem(0.0, 1.0, 100.0);
  p.integrand = {{2, 1.0}};
  p.integral_upper = 1.5;
  p.time_weight = 1.0;
  p.t_final_lower = 0.1;
  p.t_final_upper = 10.0;
  const int N = 40;
  MultipleShooting nlp(p, {N, 3});
  ASSERT_EQ(nlp.integralRow(), nlp.numConstraints() - 1);
  const SolverResult r = solveWithIpopt(nlp, nlp.pack(straightGuess(N, 1.0, 4.0)), IpoptOptions{});
  ASSERT_EQ(r.status, SolveStatus::Optimal);
  const double T = std::cbrt(12.0 / (1.5 * (1.0 - 1.0 / (N * N))));
  EXPECT_NEAR(r.objective, T, 1e-7);  // t_f alone: the integral is no longer in the objective
  EXPECT_NEAR(nlp.integralObjective(r.primal), 1.5, 1.5e-7);
  EXPECT_GT(r.constraint_multipliers[nlp.integralRow()], 0.0);  // the bound is what stops the shortening
  const GridTrajectory t = nlp.unpack(r.primal);
  for (int k = 0; k < N; ++k)
    EXPECT_NEAR(t.U(0, k), (6.0 / (T * T) - 12.0 * (k + 0.5) / N / (T * T)) / (1.0 - 1.0 / (N * N)), 1e-6) << k;
  // A bound without an integrand, or not positive, is refused.
  OcpProblem bad = p;
  bad.integral_upper = 0.0;
  EXPECT_THROW(MultipleShooting(bad, {N, 3}), std::invalid_argument);
  bad = p;
  bad.integrand.clear();
  EXPECT_THROW(MultipleShooting(bad, {N, 3}), std::invalid_argument);
}

/// Substeps, and whether the integral is bounded instead of in the objective.
class NlpDerivatives : public ::testing::TestWithParam<std::tuple<int, bool>> {
 protected:
  void SetUp() override {
    OcpProblem p = doubleIntegratorProblem(0.3, 1.0, 3.0);
    p.time_weight = 0.7;
    p.integrand = {{2, 0.5}, {3, 0.2}};
    if (std::get<1>(GetParam())) p.integral_upper = 0.37;
    p.path_constraints = {{3, -5.0, 5.0}, {0, -4.0, 4.0, true}};  // the second once per node
    p.interior_node_constraints = {{1, -10.0, 10.0}};
    p.t_final_lower = 0.5;
    p.t_final_upper = 5.0;
    p.final_conditions = std::make_shared<EndConditions>();
    p.final_lower = Eigen::Vector2d(0.5, -1.0);
    p.final_upper = Eigen::Vector2d(0.5, 1.0);
    nlp = std::make_unique<MultipleShooting>(p, MultipleShootingOptions{6, std::get<0>(GetParam())});
    std::mt19937 generator(3);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    w = Eigen::VectorXd(nlp->numVariables());
    for (int i = 0; i < w.size(); ++i) w[i] = uniform(generator);
    nlp->setDuration(w, 1.3);
    lambda = Eigen::VectorXd(nlp->numConstraints());
    for (int i = 0; i < lambda.size(); ++i) lambda[i] = uniform(generator);
  }
  std::unique_ptr<MultipleShooting> nlp;
  Eigen::VectorXd w, lambda;
};

TEST_P(NlpDerivatives, GradientAndJacobianMatchCentralDifferences) {
  testing::DifferenceChecker checker("objective gradient and constraint Jacobian");
  testing::checkGradientAndJacobian(checker, *nlp, w, testing::gridScales(*nlp, nlp->unpack(w)));
  EXPECT_TRUE(checker.notVacuous());
}

TEST_P(NlpDerivatives, HessianOfLagrangianMatchesDifferencesOfItsGradient) {
  testing::DifferenceChecker checker("Hessian of the Lagrangian");
  testing::checkHessian(checker, *nlp, w, 0.8, lambda, testing::gridScales(*nlp, nlp->unpack(w)));
  EXPECT_TRUE(checker.notVacuous());
}

// M = 3: the state-only rows at every stage point; M = 9: at every second one (pointStride()),
// where an inner point's adjoint seed lands on a stage between steps and on a step point. Each
// with the integral in the objective and bounded (its row's Jacobian and Hessian).
INSTANTIATE_TEST_SUITE_P(Substeps, NlpDerivatives, ::testing::Combine(::testing::Values(3, 9), ::testing::Bool()));

}  // namespace
}  // namespace atshift::ocp
