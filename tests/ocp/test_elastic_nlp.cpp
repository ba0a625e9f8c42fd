// The minimum-violation problem (ocp/elastic_nlp.hpp): its exact derivatives against finite
// differences, its least violation against a brute-force search and a closed form, a feasible
// problem's zero violation, and the transcription's names of rows and variables that a verdict
// quotes (MultipleShooting::constraintMeaning, variableMeaning).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "atshift/ocp/elastic_nlp.hpp"
#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/multiple_shooting.hpp"
#include "support/double_integrator.hpp"
#include "support/nlp_finite_difference.hpp"

namespace atshift::ocp {
namespace {

using testing::doubleIntegratorProblem;
using testing::straightGuess;

// min w0 + w1 subject to w0² + w1² <= 1 and w0·w1 >= b, with 0 <= w1 <= 0.8. The disc allows
// w0·w1 up to 1/2: for b = 2 the problem is infeasible, for b = 0.25 it is feasible.
class DiscAndHyperbola : public Nlp {
 public:
  explicit DiscAndHyperbola(double b) : b_(b) {}
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 2; }
  void bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper, Eigen::Ref<Eigen::VectorXd> g_lower,
              Eigen::Ref<Eigen::VectorXd> g_upper) const override {
    w_lower << -kInfinity, 0.0;
    w_upper << kInfinity, 0.8;
    g_lower << -kInfinity, b_;
    g_upper << 1.0, kInfinity;
  }
  void variableScale(Eigen::Ref<Eigen::VectorXd> scale) const override { scale.setOnes(); }
  const std::vector<int>& jacobianRows() const override { return jr_; }
  const std::vector<int>& jacobianCols() const override { return jc_; }
  const std::vector<int>& hessianRows() const override { return hr_; }
  const std::vector<int>& hessianCols() const override { return hc_; }
  double objective(const Eigen::Ref<const Eigen::VectorXd>& w) override { return w[0] + w[1]; }
  void objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> g) override { g << 1.0, 1.0; }
  void constraints(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) override {
    g << w[0] * w[0] + w[1] * w[1], w[0] * w[1];
  }
  void jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> v) override {
    v << 2.0 * w[0], 2.0 * w[1], w[1], w[0];
  }
  void hessianValues(const Eigen::Ref<const Eigen::VectorXd>&, double, const Eigen::Ref<const Eigen::VectorXd>& lambda,
                     Eigen::Ref<Eigen::VectorXd> v) override {
    v << 2.0 * lambda[0], lambda[1], 2.0 * lambda[0];  // (0,0), (1,0), (1,1)
  }

 private:
  double b_;
  std::vector<int> jr_{0, 0, 1, 1}, jc_{0, 1, 0, 1}, hr_{0, 1, 1}, hc_{0, 0, 1};
};

TEST(ElasticNlp, DerivativesMatchCentralDifferences) {
  DiscAndHyperbola nlp(2.0);
  const Eigen::Vector2d w0(0.3, 0.6);
  ElasticNlp elastic(nlp, w0);
  ASSERT_EQ(elastic.relaxedRows(), 2);
  ASSERT_EQ(elastic.relaxedBounds(), 1);  // w1's; w0 has none
  std::mt19937 generator(5);
  std::uniform_real_distribution<double> uniform(0.1, 1.0);
  Eigen::VectorXd z(elastic.numVariables()), lambda(elastic.numConstraints()), scale(elastic.numVariables());
  for (int i = 0; i < z.size(); ++i) z[i] = uniform(generator);
  for (int i = 0; i < lambda.size(); ++i) lambda[i] = uniform(generator) - 0.5;
  elastic.variableScale(scale);
  atshift::testing::DifferenceChecker jacobian("elastic gradient and Jacobian");
  atshift::testing::checkGradientAndJacobian(jacobian, elastic, z, scale);
  EXPECT_TRUE(jacobian.notVacuous());
  atshift::testing::DifferenceChecker hessian("elastic Hessian of the Lagrangian");
  atshift::testing::checkHessian(hessian, elastic, z, 0.7, lambda, scale);
  EXPECT_TRUE(hessian.notVacuous());
  // The start satisfies every relaxed row with its slacks at the start's violations.
  const Eigen::VectorXd start = elastic.start(Eigen::Vector2d(2.0, 0.9));
  Eigen::VectorXd wl(elastic.numVariables()), wu(elastic.numVariables()), gl(elastic.numConstraints()),
      gu(elastic.numConstraints()), g(elastic.numConstraints());
  elastic.bounds(wl, wu, gl, gu);
  elastic.constraints(start, g);
  for (int i = 0; i < g.size(); ++i) {
    EXPECT_GE(g[i], gl[i] - 1e-12) << i;
    EXPECT_LE(g[i], gu[i] + 1e-12) << i;
  }
  const std::vector<ElasticItem> items = elastic.items(start);
  EXPECT_NEAR(elastic.objective(start), 3.81 / items[0].scale + 0.2 / items[1].scale + 0.1 / items[2].scale, 1e-12);
  EXPECT_NEAR(items[0].violation, 3.81, 1e-12);
  EXPECT_NEAR(items[1].violation, 0.2, 1e-12);
  EXPECT_NEAR(items[2].violation, 0.1, 1e-12);
}

TEST(ElasticNlp, TheLeastViolationOfAnInfeasibleProblemIsEvidenceAndMatchesABruteForceSearch) {
  DiscAndHyperbola nlp(2.0);
  const Eigen::Vector2d w0(0.3, 0.6);
  const MinimumViolation least = solveMinimumViolation(nlp, w0, IpoptOptions{});
  ASSERT_TRUE(converged(least.solver.status)) << toString(least.solver.status);
  EXPECT_TRUE(least.evidence());
  EXPECT_FALSE(least.feasible());
  ASSERT_FALSE(least.violated.empty());
  // Independent: the weighted l1 violation Σ dist_i(w)/s_i over a fine grid of w, with the same
  // scales (the items' own), never goes below the solver's least violation.
  ElasticNlp elastic(nlp, w0);
  const std::vector<ElasticItem> items = elastic.items(elastic.start(w0));
  auto violation = [&](double a, double b) {
    const double g0 = a * a + b * b, g1 = a * b;
    return std::max(0.0, g0 - 1.0) / items[0].scale + std::max(0.0, 2.0 - g1) / items[1].scale +
           (std::max(0.0, b - 0.8) + std::max(0.0, -b)) / items[2].scale;
  };
  double best = std::numeric_limits<double>::infinity();
  for (double a = -3.0; a <= 3.0; a += 2e-3)
    for (double b = -1.0; b <= 3.0; b += 2e-3) best = std::min(best, violation(a, b));
  EXPECT_GT(least.total, 0.1);
  EXPECT_LE(least.total, best * (1.0 + 1e-6));
  EXPECT_GE(least.total, best * (1.0 - 1e-2));  // the grid's resolution
  EXPECT_NEAR(least.total, violation(least.w[0], least.w[1]), 1e-7);
}

TEST(ElasticNlp, AFeasibleProblemHasNoViolationAndAFeasiblePoint) {
  DiscAndHyperbola nlp(0.25);
  const MinimumViolation least = solveMinimumViolation(nlp, Eigen::Vector2d(2.0, 2.0), IpoptOptions{});
  ASSERT_TRUE(least.feasible()) << toString(least.solver.status) << ", total " << least.total;
  EXPECT_LE(least.w.squaredNorm(), 1.0 + 1e-6);
  EXPECT_GE(least.w[0] * least.w[1], 0.25 - 1e-6);
  EXPECT_GE(least.w[1], -1e-6);
  EXPECT_LE(least.w[1], 0.8 + 1e-6);
}

TEST(ElasticNlp, ADoubleIntegratorThatCannotReachItsEndInTimeNamesTheEndAndTheControl) {
  // From rest to p = 1 and rest within t_f <= 1 with |a| <= 1: the farthest reach in 1 s is
  // 1/4 (bang-bang), so the least violation relaxes the end state or the controls; the
  // continuity rows and the given start stay hard.
  OcpProblem p = doubleIntegratorProblem(0.0, 1.0, 1.0);
  p.time_weight = 1.0;
  p.t_final_lower = 0.1;
  p.t_final_upper = 1.0;
  const int N = 20;
  MultipleShooting nlp(p, {N, 2});
  const MinimumViolation least = solveMinimumViolation(nlp, nlp.pack(straightGuess(N, 1.0, 1.0)), IpoptOptions{});
  ASSERT_TRUE(least.evidence()) << toString(least.solver.status);
  // The duration is not relaxable: it sits on its bound, the longest shift the problem admits.
  EXPECT_NEAR(least.w[nlp.timeIndex()], 1.0, 1e-6);
  bool names_end_or_control = false;
  for (const ElasticItem& item : least.violated) {
    ASSERT_TRUE(item.is_bound);  // this problem has no path rows
    const MultipleShooting::Meaning m = nlp.variableMeaning(item.index);
    EXPECT_TRUE(m.kind == MultipleShooting::Meaning::State || m.kind == MultipleShooting::Meaning::Control);
    if (m.kind == MultipleShooting::Meaning::State) {
      EXPECT_EQ(m.interval, N);  // only the end is fixed
    }
    names_end_or_control = true;
  }
  EXPECT_TRUE(names_end_or_control);
  // Dynamics hold at the least-violation point.
  Eigen::VectorXd g(nlp.numConstraints());
  nlp.constraints(least.w, g);
  for (int k = 0; k < N; ++k) EXPECT_LE(g.segment(nlp.continuityRow(k), 2).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_GT(least.total, 0.0);
}

TEST(MultipleShootingMeaning, RowsAndVariablesAreNamedByTheirPlaceInTheLayout) {
  OcpProblem p = doubleIntegratorProblem(0.3, 1.0, 3.0);
  p.time_weight = 1.0;
  p.path_constraints = {{3, -5.0, 5.0}, {0, -4.0, 4.0, true}};
  p.interior_node_constraints = {{1, -10.0, 10.0}};
  p.t_final_lower = 0.5;
  p.t_final_upper = 5.0;
  p.final_conditions = std::make_shared<testing::EndConditions>();
  p.final_lower = Eigen::Vector2d(0.5, -1.0);
  p.final_upper = Eigen::Vector2d(0.5, 1.0);
  const int N = 5, M = 3;
  MultipleShooting nlp(p, {N, M});
  using Meaning = MultipleShooting::Meaning;
  int counts[9] = {};
  for (int row = 0; row < nlp.numConstraints(); ++row) {
    const Meaning m = nlp.constraintMeaning(row);
    ++counts[m.kind];
    EXPECT_GE(m.time_fraction, 0.0);
    EXPECT_LE(m.time_fraction, 1.0);
    EXPECT_EQ(nlp.relaxableConstraint(row), m.kind != Meaning::Continuity && m.kind != Meaning::DurationLink);
    if (m.kind == Meaning::Path) {
      EXPECT_TRUE(m.entry == 3 || m.entry == 0) << row;
    }
    if (m.kind == Meaning::InteriorNode) {
      EXPECT_EQ(m.entry, 1);
    }
  }
  EXPECT_EQ(counts[Meaning::Continuity], 2 * N);
  EXPECT_EQ(counts[Meaning::DurationLink], N - 1);
  EXPECT_EQ(counts[Meaning::InteriorNode], N - 1);
  EXPECT_EQ(counts[Meaning::Final], 2);
  // The control-dependent row at both ends of every interval, the state-only one at each start
  // node and at the last node, and at the 4M − 1 inner stage points of every interval.
  EXPECT_EQ(counts[Meaning::Path], 2 * N + N + 1 + N * (4 * M - 1));
  for (int k = 0; k < N; ++k) {
    const Meaning c = nlp.constraintMeaning(nlp.continuityRow(k) + 1);
    EXPECT_EQ(c.kind, Meaning::Continuity);
    EXPECT_EQ(c.interval, k);
    EXPECT_EQ(c.entry, 1);
    EXPECT_DOUBLE_EQ(c.time_fraction, (k + 1.0) / N);
  }
  EXPECT_EQ(nlp.constraintMeaning(nlp.finalConditionRow() + 1).entry, 1);
  // Variables: x_0 and the duration's copies stay hard, the later states and the controls not.
  for (int k = 0; k <= N; ++k) {
    const Meaning x = nlp.variableMeaning(nlp.stateIndex(k) + 1);
    EXPECT_EQ(x.kind, Meaning::State);
    EXPECT_EQ(x.interval, k);
    EXPECT_EQ(nlp.relaxableBound(nlp.stateIndex(k)), k > 0);
    if (k == N) continue;
    EXPECT_EQ(nlp.variableMeaning(nlp.controlIndex(k)).kind, Meaning::Control);
    EXPECT_TRUE(nlp.relaxableBound(nlp.controlIndex(k)));
    EXPECT_EQ(nlp.variableMeaning(nlp.timeIndex(k)).kind, Meaning::Duration);
    EXPECT_FALSE(nlp.relaxableBound(nlp.timeIndex(k)));
  }
}

}  // namespace
}  // namespace atshift::ocp
