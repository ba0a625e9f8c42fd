#pragma once
// A one-variable NLP for tests of the Ipopt layer (test_ipopt_divergence.cpp, test_ipopt_cpu_limit.cpp).
#include <vector>

#include "atshift/ocp/nlp.hpp"
#include "atshift/ocp/ocp_problem.hpp"

namespace atshift::ocp::test_nlp {

// min c·x subject to x² <= b. With b = 0 the only feasible point is x = 0, where the
// constraint's gradient vanishes: no multiplier satisfies c + 2·λ·x = 0 there, and the
// multipliers of the iterates grow without bound as they approach it (a failure of every
// constraint qualification, the degeneracy of the failing downshifts in miniature). With
// b = 1 the optimum x = -1 (c = 1) has the multiplier 1/2.
class OneSquare : public Nlp {
 public:
  OneSquare(double c, double b) : c_(c), b_(b) {}
  int numVariables() const override { return 1; }
  int numConstraints() const override { return 1; }
  void bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper, Eigen::Ref<Eigen::VectorXd> g_lower,
              Eigen::Ref<Eigen::VectorXd> g_upper) const override {
    w_lower[0] = -kInfinity;
    w_upper[0] = kInfinity;
    g_lower[0] = -kInfinity;
    g_upper[0] = b_;
  }
  void variableScale(Eigen::Ref<Eigen::VectorXd> scale) const override { scale.setOnes(); }
  const std::vector<int>& jacobianRows() const override { return zero_; }
  const std::vector<int>& jacobianCols() const override { return zero_; }
  const std::vector<int>& hessianRows() const override { return zero_; }
  const std::vector<int>& hessianCols() const override { return zero_; }
  double objective(const Eigen::Ref<const Eigen::VectorXd>& w) override { return c_ * w[0]; }
  void objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>&, Eigen::Ref<Eigen::VectorXd> g) override { g[0] = c_; }
  void constraints(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) override { g[0] = w[0] * w[0]; }
  void jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> v) override { v[0] = 2.0 * w[0]; }
  void hessianValues(const Eigen::Ref<const Eigen::VectorXd>&, double, const Eigen::Ref<const Eigen::VectorXd>& lambda,
                     Eigen::Ref<Eigen::VectorXd> v) override {
    v[0] = 2.0 * lambda[0];
  }

 private:
  double c_, b_;
  std::vector<int> zero_{0};
};

}  // namespace atshift::ocp::test_nlp
