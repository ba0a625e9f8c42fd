// IpoptOptions::max_hessian_perturbation: the cap on the Hessian regularisation δ that Ipopt adds
// to correct the inertia of its KKT matrix reaches Ipopt, and past it Ipopt does not take the step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/nlp.hpp"
#include "atshift/ocp/ocp_problem.hpp"

namespace atshift::ocp {
namespace {

// min x⁴ − x², no constraints: minima at x = ±1/√2. At x0 = 0.1 the Hessian is 12·x0² − 2 = −1.88,
// so the first step needs δ > 1.88: Ipopt's trials run 1e-4, 1e-2, 1, 100 (its first growth
// factor is 100), and δ = 100 corrects it.
class DoubleWell : public Nlp {
 public:
  int numVariables() const override { return 1; }
  int numConstraints() const override { return 0; }
  void bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper, Eigen::Ref<Eigen::VectorXd>,
              Eigen::Ref<Eigen::VectorXd>) const override {
    w_lower[0] = -kInfinity;
    w_upper[0] = kInfinity;
  }
  void variableScale(Eigen::Ref<Eigen::VectorXd> scale) const override { scale.setOnes(); }
  const std::vector<int>& jacobianRows() const override { return none_; }
  const std::vector<int>& jacobianCols() const override { return none_; }
  const std::vector<int>& hessianRows() const override { return zero_; }
  const std::vector<int>& hessianCols() const override { return zero_; }
  double objective(const Eigen::Ref<const Eigen::VectorXd>& w) override { return w[0] * w[0] * (w[0] * w[0] - 1.0); }
  void objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) override {
    g[0] = 4.0 * w[0] * w[0] * w[0] - 2.0 * w[0];
  }
  void constraints(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd>) override {}
  void jacobianValues(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd>) override {}
  void hessianValues(const Eigen::Ref<const Eigen::VectorXd>& w, double sigma, const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::VectorXd> v) override {
    v[0] = sigma * (12.0 * w[0] * w[0] - 2.0);
  }

 private:
  std::vector<int> none_, zero_{0};
};

TEST(IpoptRegularization, AboveTheCapIpoptTakesNoRegularisedStep) {
  DoubleWell nlp;
  IpoptOptions options;
  double largest = 0.0;
  options.on_iteration = [&](const IterationReport& r) { largest = std::max(largest, r.regularization); };
  const SolverResult free_run = solveWithIpopt(nlp, Eigen::VectorXd::Constant(1, 0.1), options);
  ASSERT_EQ(free_run.status, SolveStatus::Optimal) << free_run.solver_message;
  EXPECT_NEAR(std::abs(free_run.primal[0]), std::sqrt(0.5), 1e-7);
  EXPECT_GT(largest, 1.88) << "the first step needs the regularisation";
  // Capped below what the step needs: no step is taken with a regularisation above the cap; Ipopt
  // goes to its restoration phase, which at a point without constraints to restore fails at
  // once, and the solve ends without an optimum.
  largest = 0.0;
  options.max_hessian_perturbation = 1.0;
  const SolverResult capped = solveWithIpopt(nlp, Eigen::VectorXd::Constant(1, 0.1), options);
  EXPECT_NE(capped.status, SolveStatus::Optimal) << toString(capped.status);
  EXPECT_LE(largest, 1.0);
  // Capped above it, the solve is the free one.
  options.max_hessian_perturbation = 1e3;
  const SolverResult roomy = solveWithIpopt(nlp, Eigen::VectorXd::Constant(1, 0.1), options);
  EXPECT_EQ(roomy.status, SolveStatus::Optimal);
  EXPECT_EQ(roomy.iterations, free_run.iterations);
}

}  // namespace
}  // namespace atshift::ocp
