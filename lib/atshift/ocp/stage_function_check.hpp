#pragma once
// A finite-difference check of a StageFunction's derivatives, for whoever writes a model of
// their own (in the manner of Crocoddyl's ActionModelNumDiff and Drake's derivative tests): at
// one point z = [x; u] it compares, entry by entry,
//
//   the Jacobian      J_ij = ∂h_i/∂z_j             (calcDiff)   with central differences of h (calc)
//   every Hessian     H^i_jk = ∂²h_i/∂z_j∂z_k      (calcHessian with weights e_i, one output at a
//                                                  time)        with central differences of J (calcDiff)
//   the values        h_i of calcDiff              with h_i of calc (to the row's round-off)
//
// by the project's rule (central_differences.hpp: two steps h_j and h_j/2, h_j =
// relative_step·s_j from per-variable scales s_j, each entry against its own error estimate).
// The result names the worst entries, as "df[1]/du[0]" or "d2y[0]/dx[1]du[0]" (f: the first nx
// values, the dynamics; y: the outputs after them), and fails a check that resolved too few
// entries to mean anything. It costs 4·(nx+nu) calc and as many calcDiff evaluations, and nh
// calcHessian ones.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "atshift/ocp/central_differences.hpp"
#include "atshift/ocp/stage_function.hpp"

namespace atshift::ocp {

struct StageFunctionCheckOptions {
  /// Typical magnitudes of x and u (> 0 each, sizes nx and nu): the steps are relative to them,
  /// so give them where a variable's size is not that of its value at the point (a speed near
  /// zero, a torsion of 0.01 rad). Empty: |z_j|, or 1 where z_j = 0.
  Eigen::VectorXd x_scales, u_scales;
  DifferenceCheckOptions differences{};
  bool hessians = true;   ///< false: values and Jacobian only
  int reported_entries = 10;  ///< how many failed (and unchecked) entries the result keeps
};

/// One compared entry that failed or could not be resolved.
struct StageFunctionEntry {
  enum class Kind { Value, Jacobian, Hessian };
  Kind kind = Kind::Jacobian;
  int output = 0;    ///< i of h_i
  int variable = 0;  ///< j of z_j (Jacobian and Hessian)
  int second = 0;    ///< k of z_k (Hessian)
  double analytic = 0.0;
  double finite_difference = 0.0;  ///< D2 (for a value: calc's h_i)
  double bound = 0.0;              ///< what |analytic − finite_difference| had to stay within
  /// "df[1]/dx[0]", "d2y[2]/dx[1]du[0]", "y[3] of calcDiff".
  std::string name(int nx) const;
};

struct StageFunctionCheck {
  int nx = 0;
  int compared = 0, nonzero = 0, checked = 0, negligible = 0, failed = 0;
  int unchecked() const { return nonzero - checked; }
  double uncheckedFraction() const { return nonzero > 0 ? static_cast<double>(unchecked()) / nonzero : 0.0; }
  /// The failed entries, worst first (largest |analytic − finite_difference| / bound), at most
  /// reported_entries of them.
  std::vector<StageFunctionEntry> worst;
  /// Examples of nonzero entries the differences could not resolve.
  std::vector<StageFunctionEntry> unresolved;
  double max_unchecked_fraction = 0.02;
  /// No entry failed, some were checked, and no more than max_unchecked_fraction of the nonzero
  /// ones were left unchecked.
  bool passed() const;
  /// The counts on one line, then one line per reported entry.
  std::string report() const;
};

/// Checks `function` at (x, u). Throws std::invalid_argument when x, u or the scales do not have
/// the function's sizes or a scale is not positive.
StageFunctionCheck checkStageFunction(const StageFunction& function, const Eigen::VectorXd& x,
                                      const Eigen::VectorXd& u, const StageFunctionCheckOptions& options = {});

}  // namespace atshift::ocp
