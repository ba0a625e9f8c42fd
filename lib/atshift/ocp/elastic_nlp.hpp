#pragma once
// ElasticNlp: the minimum-violation problem of an Nlp, the evidence behind a verdict of
// infeasibility (docs/model.md §17, "Verdicts").
//
// Ipopt's "local infeasibility" says only that its restoration phase found no feasible point from
// where it stood; it is no proof that there is none. The minimum-violation problem asks the
// question directly: with every relaxable item (a constraint row, or a variable's bounds) given an
// elastic pair of slacks,
//
//     min   Σ_i (p_i + n_i) / s_i
//     s.t.  g_lo,i ≤ g_i(w) − p_i + n_i ≤ g_hi,i      relaxable rows
//           g_lo,i ≤ g_i(w) ≤ g_hi,i                   the other rows (the dynamics: continuity)
//           w_lo,j ≤ w_j − p_j + n_j ≤ w_hi,j          relaxable bounds, as rows; w_j itself within
//                                                        kBoundReach of its scale beyond a range,
//                                                        free where the bound fixes a value
//           w_lo,j ≤ w_j ≤ w_hi,j                      the other bounds (a given start, the duration)
//           p, n ≥ 0
//
// (the l1 "elastic mode" of SQP codes such as SNOPT). Its feasible set is never empty where the
// hard part is feasible alone, which for a transcription of an OCP with a given start and free
// controls is any trajectory integrated forward. At its optimum, a positive Σ is a certificate of
// local infeasibility that names what must give: which row or bound, by how much. A zero Σ comes
// with a feasible point of the original problem, a start from which to solve it again.
//
// Scales s_i make the sum a sum of comparable numbers: for a bound, the variable's typical
// magnitude (Nlp::variableScale); for a row, its sensitivity to typical moves of the variables at
// the start point, s_i = Σ_j |∂g_i/∂w_j|·scale_j (what Ipopt's gradient-based scaling normalises),
// at least 1e-8 of the largest.
//
// Layout of the elastic problem's variables: [w (n); p, n for each relaxed row; p, n for each
// relaxed bound]; of its rows: the Nlp's m rows, then one per relaxed bound. The objective is
// linear, so the Hessian of its Lagrangian is the Nlp's at σ = 0 with the same row multipliers
// (the bound rows are linear): the Nlp's pattern, values from Nlp::hessianValues.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/nlp.hpp"

namespace atshift::ocp {

/// A relaxable constraint row or variable bound of an Nlp, as the minimum-violation problem saw it.
struct ElasticItem {
  bool is_bound = false;  ///< a variable's bounds (index into w), or a constraint row (index into g)
  int index = 0;
  double value = 0.0;     ///< g_i(w) or w_j at the minimum-violation point
  double lower = 0.0, upper = 0.0;
  double violation = 0.0; ///< distance of value from [lower, upper], in the item's units
  double scale = 1.0;     ///< s_i
  double scaledViolation() const { return violation / scale; }
};

class ElasticNlp : public Nlp {
 public:
  /// `nlp` must outlive this object; the scales are computed at `w0`.
  ElasticNlp(Nlp& nlp, const Eigen::Ref<const Eigen::VectorXd>& w0);

  int numVariables() const override { return n_ + 2 * (rows_ + bounds_); }
  int numConstraints() const override { return m_ + bounds_; }
  void bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper,
              Eigen::Ref<Eigen::VectorXd> g_lower, Eigen::Ref<Eigen::VectorXd> g_upper) const override;
  void variableScale(Eigen::Ref<Eigen::VectorXd> scale) const override;
  const std::vector<int>& jacobianRows() const override { return jac_rows_; }
  const std::vector<int>& jacobianCols() const override { return jac_cols_; }
  const std::vector<int>& hessianRows() const override { return nlp_.hessianRows(); }
  const std::vector<int>& hessianCols() const override { return nlp_.hessianCols(); }
  double objective(const Eigen::Ref<const Eigen::VectorXd>& z) override;
  void objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> gradient) override;
  void constraints(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> g) override;
  void jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> values) override;
  void hessianValues(const Eigen::Ref<const Eigen::VectorXd>& z, double sigma,
                     const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> values) override;

  /// The elastic start: w0 with each slack at the violation it has there.
  Eigen::VectorXd start(const Eigen::Ref<const Eigen::VectorXd>& w0);
  /// Every relaxed item at z, with its violation (all of them, violated or not).
  std::vector<ElasticItem> items(const Eigen::Ref<const Eigen::VectorXd>& z);
  int relaxedRows() const { return rows_; }
  /// How far beyond a relaxed bound its variable may go, in units of its scale: far enough to
  /// measure a violation, not so far that the model leaves its domain (an engine speed through
  /// zero, where the converter's speed ratio is not defined).
  static constexpr double kBoundReach = 0.25;
  int relaxedBounds() const { return bounds_; }

 private:
  Nlp& nlp_;
  int n_, m_, rows_ = 0, bounds_ = 0;
  std::vector<int> row_of_;    ///< per relaxed row pair: the Nlp's row
  std::vector<int> bound_of_;  ///< per relaxed bound pair: the Nlp's variable
  Eigen::VectorXd w_lo_, w_hi_, g_lo_, g_hi_, w_scale_;
  Eigen::VectorXd weight_;     ///< 1/s per slack pair (rows, then bounds)
  std::vector<int> jac_rows_, jac_cols_;
  Eigen::VectorXd g_;          ///< scratch: the Nlp's rows
};

/// The minimum-violation problem's solution.
struct MinimumViolation {
  SolverResult solver;
  Eigen::VectorXd w;                ///< the point found, in the Nlp's variables
  std::vector<ElasticItem> violated;  ///< items violated by more than the tolerance, largest scaled violation first
  double total = 0.0;               ///< Σ of the scaled violations
  /// The solve converged and some item stays violated: evidence of infeasibility.
  bool evidence() const { return converged(solver.status) && !violated.empty(); }
  /// The solve converged with nothing violated: w is a feasible point of the Nlp.
  bool feasible() const { return converged(solver.status) && violated.empty(); }
};

/// Solves the minimum-violation problem of `nlp` from w0. An item counts as violated where its
/// scaled violation exceeds `tolerance` (relative to its scale s_i).
MinimumViolation solveMinimumViolation(Nlp& nlp, const Eigen::VectorXd& w0, const IpoptOptions& options,
                                       double tolerance = 1e-5);

}  // namespace atshift::ocp
