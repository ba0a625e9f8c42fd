#pragma once
// Nlp: a smooth nonlinear program
//     min f(w)  s.t.  g_lo ≤ g(w) ≤ g_hi,  w_lo ≤ w ≤ w_hi
// with exact sparse first and second derivatives: the constraint Jacobian and the lower
// triangle of the Hessian of the Lagrangian σ·f + λ'g, each as a fixed triplet pattern.
// Transcriptions implement it; solver adapters (Ipopt) consume it. Evaluations at the same w
// may share work: implementations cache by w.

#include <Eigen/Core>
#include <vector>

namespace atshift::ocp {

class Nlp {
 public:
  virtual ~Nlp() = default;
  virtual int numVariables() const = 0;
  virtual int numConstraints() const = 0;
  virtual void bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper,
                      Eigen::Ref<Eigen::VectorXd> g_lower, Eigen::Ref<Eigen::VectorXd> g_upper) const = 0;
  /// Typical magnitude of each variable (the adapter scales w by it).
  virtual void variableScale(Eigen::Ref<Eigen::VectorXd> scale) const = 0;
  /// Factor the solver multiplies the objective by (Ipopt's obj_scaling_factor).
  virtual double objectiveScale() const { return 1.0; }

  virtual const std::vector<int>& jacobianRows() const = 0;
  virtual const std::vector<int>& jacobianCols() const = 0;
  virtual const std::vector<int>& hessianRows() const = 0;  ///< lower triangle: row >= col
  virtual const std::vector<int>& hessianCols() const = 0;

  virtual double objective(const Eigen::Ref<const Eigen::VectorXd>& w) = 0;
  virtual void objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> gradient) = 0;
  virtual void constraints(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) = 0;
  virtual void jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> values) = 0;
  virtual void hessianValues(const Eigen::Ref<const Eigen::VectorXd>& w, double sigma,
                             const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> values) = 0;

  /// What the minimum-violation problem (elastic_nlp.hpp) may relax: a constraint row, and a
  /// variable's bounds. Rows and bounds that define the problem rather than constrain it (a
  /// transcription's continuity rows, a given start) are not; every other one is by default.
  virtual bool relaxableConstraint(int /*row*/) const { return true; }
  virtual bool relaxableBound(int /*variable*/) const { return true; }
};

}  // namespace atshift::ocp
