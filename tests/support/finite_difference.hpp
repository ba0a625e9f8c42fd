#pragma once
// The one finite-difference checker of the test suite: every entry of an analytic Jacobian
// (or Hessian, as the Jacobian of an analytic gradient) is judged against its own error
// estimate, and a check that resolves too few entries fails instead of passing vacuously.
//
// For variable j with typical magnitude s_j (> 0, given by the caller) the step is
// h_j = relative_step·s_j. Two central differences are taken, D1 at h_j and D2 at h_j/2 (each
// divided by the step as represented, (x+h) − (x−h)). For output i:
//
//   FD_ij        = D2_ij
//   estimate_ij  = |D1_ij − D2_ij|                      truncation (and noise) of D2: 3× its
//                                                       error when that is O(h²); across a
//                                                       table knot (O(h)) at least ½ of it
//                + roundoff_factor·eps·M_i / h_j        round-off floor; M_i = max |f_i| over the
//                                                       evaluations + Σ_k |D1_ik|·s_k (+ the
//                                                       caller's term sizes): the size of the
//                                                       terms f_i is summed from
//   pass  ⇔  |analytic_ij − FD_ij| ≤ estimate_factor·estimate_ij + relative_tolerance·|analytic_ij|
//
// An entry with analytic_ij ≠ 0 counts as *checked* when estimate_factor·estimate_ij ≤
// resolution·|analytic_ij|: the comparison would catch a relative error of `resolution` (so
// any sign error). Otherwise it is *unchecked*, unless |analytic_ij|·s_j ≤
// negligible_factor·eps·M_i: then it is rounding noise of an exact zero (a speed map's 1e-17)
// and is compared like a zero entry. notVacuous() fails when nothing was checked or when more
// than max_unchecked_fraction of the nonzero entries were unchecked. Zero analytic entries are
// compared too: their differences must vanish within the estimate.
//
// The old form, |analytic − FD| ≤ tol·(1 + |analytic|), left every entry below about tol
// unchecked (a road-load curvature of 1e-8 changed a hundredfold passed it). Here such an
// entry is resolved down to its row's round-off, eps·M_i/h_j.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace atshift::testing {

struct DifferenceCheckOptions {
  /// h_j = relative_step·s_j for D1, half of it for D2. Chosen against 3e-5 and 1e-5 on this
  /// suite: the largest step keeps the round-off floor (eps·M/h ≈ 2e-12·M/s) lowest, so the
  /// fewest small entries go unchecked, while its truncation error is estimated, not assumed.
  double relative_step = 1e-4;
  /// c: D2's error is about estimate/3 when the truncation is O(h²) and at most 2× the
  /// estimate across a knot of a cubic table: c = 4 covers both with margin.
  double estimate_factor = 4.0;
  /// Relative floor of the bound. It covers the one way |D1 − D2| underestimates: when D2's
  /// smooth O(h²) error and a table knot's error cancel in the difference (seen once in this
  /// suite: a spline slope 0.01 rpm from a knot, error 1.1e-8 = 3.6e-9 relative, against
  /// c·estimate = 5.9e-9). Any error larger than 1e-8 of an entry is still caught.
  double relative_tolerance = 1e-8;
  /// Round-off of a central difference at step h/2 of terms of size M is ~2·eps·M/h: 10 gives
  /// a factor 5 over that.
  double roundoff_factor = 10.0;
  /// An entry is checked when the comparison would detect a relative error of this size.
  double resolution = 0.1;
  /// An analytic entry with |a_ij|·s_j ≤ negligible_factor·eps·M_i (its effect over its
  /// variable's typical range is 100 rounding units of its row) is noise of an exact zero.
  double negligible_factor = 100.0;
  /// notVacuous() fails when more than this fraction of the nonzero analytic entries is unchecked.
  double max_unchecked_fraction = 0.02;
};

/// The two central differences of f: R^n -> R^m at x and the error estimate of the finer one,
/// entry by entry (the rule at the top of this file). `term_magnitudes` (optional, m entries):
/// the size of the terms each f_i is summed from, when the caller knows it better than the
/// estimate M_i (f_i a sum that cancels).
struct DifferenceTable {
  Eigen::MatrixXd fine;      ///< D2, step h_j/2: the finite-difference derivative
  Eigen::MatrixXd coarse;    ///< D1, step h_j
  Eigen::MatrixXd estimate;  ///< |D1 − D2| + roundoff_factor·eps·M_i/h_j
  Eigen::VectorXd magnitude; ///< M_i
};

template <class F>
DifferenceTable centralDifferences(const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& scales,
                                   const DifferenceCheckOptions& options = {},
                                   const Eigen::VectorXd& term_magnitudes = Eigen::VectorXd()) {
  const Eigen::Index n = x.size();
  if (scales.size() != n || !(scales.minCoeff() > 0.0))
    throw std::invalid_argument("centralDifferences: one positive scale per variable expected");
  DifferenceTable t;
  std::vector<double> steps(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    steps[static_cast<std::size_t>(j)] = options.relative_step * scales[j];
    for (int level = 0; level < 2; ++level) {
      const double h = steps[static_cast<std::size_t>(j)] / (level == 0 ? 1.0 : 2.0);
      Eigen::VectorXd xp = x, xm = x;
      xp[j] = x[j] + h;
      xm[j] = x[j] - h;
      const Eigen::VectorXd fp = f(xp), fm = f(xm);
      if (j == 0 && level == 0) {
        t.fine.resize(fp.size(), n);
        t.coarse.resize(fp.size(), n);
        t.magnitude = Eigen::VectorXd::Zero(fp.size());
      }
      if (fp.size() != t.fine.rows() || fm.size() != t.fine.rows())
        throw std::invalid_argument("centralDifferences: f changed its size");
      (level == 0 ? t.coarse : t.fine).col(j) = (fp - fm) / (xp[j] - xm[j]);  // the steps as represented
      t.magnitude = t.magnitude.cwiseMax(fp.cwiseAbs()).cwiseMax(fm.cwiseAbs());
    }
  }
  const Eigen::Index m = t.fine.rows();
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < n; ++j) t.magnitude[i] += std::abs(t.coarse(i, j)) * scales[j];
  if (term_magnitudes.size() > 0) {
    if (term_magnitudes.size() != m) throw std::invalid_argument("centralDifferences: one term magnitude per output");
    t.magnitude += term_magnitudes.cwiseAbs();
  }
  const double eps = std::numeric_limits<double>::epsilon();
  t.estimate.resize(m, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < m; ++i)
      t.estimate(i, j) = std::abs(t.coarse(i, j) - t.fine(i, j)) +
                         options.roundoff_factor * eps * t.magnitude[i] / steps[static_cast<std::size_t>(j)];
  return t;
}

class DifferenceChecker {
 public:
  explicit DifferenceChecker(std::string what, DifferenceCheckOptions options = {})
      : what_(std::move(what)), options_(options) {}

  const DifferenceCheckOptions& options() const { return options_; }
  int comparedEntries() const { return compared_; }
  int nonzeroEntries() const { return nonzero_; }
  int checkedEntries() const { return checked_; }
  int uncheckedEntries() const { return nonzero_ - checked_; }
  int failedEntries() const { return failed_; }
  int negligibleEntries() const { return negligible_; }

  /// The Jacobian of f: R^n -> R^m at x (`f` maps an Eigen::VectorXd to something convertible
  /// to one) against `analytic` (m × n). `scales`: each variable's typical magnitude (> 0).
  /// Every failing entry is reported with ADD_FAILURE (the first 20 in full).
  /// `term_magnitudes` (optional, m entries): the size of the terms each f_i is summed from when
  /// the caller knows it better than the estimate below (f_i a sum that cancels).
  template <class F>
  void jacobian(const std::string& label, const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& scales,
                const Eigen::MatrixXd& analytic, const Eigen::VectorXd& term_magnitudes = Eigen::VectorXd()) {
    const DifferenceTable t = centralDifferences(f, x, scales, options_, term_magnitudes);
    ASSERT_EQ(analytic.rows(), t.fine.rows()) << label;
    ASSERT_EQ(analytic.cols(), t.fine.cols()) << label;
    const double eps = std::numeric_limits<double>::epsilon();
    for (Eigen::Index j = 0; j < analytic.cols(); ++j)
      for (Eigen::Index i = 0; i < analytic.rows(); ++i) {
        const double a = analytic(i, j), fd = t.fine(i, j), estimate = t.estimate(i, j);
        const double bound = options_.estimate_factor * estimate + options_.relative_tolerance * std::abs(a);
        ++compared_;
        if (a != 0.0 && std::abs(a) * scales[j] <= options_.negligible_factor * eps * t.magnitude[i]) {
          ++negligible_;  // rounding noise of an exact zero: compared as a zero
        } else if (a != 0.0) {
          ++nonzero_;
          if (options_.estimate_factor * estimate <= options_.resolution * std::abs(a)) {
            ++checked_;
          } else if (unchecked_examples_.size() < 10) {
            std::ostringstream out;
            out << label << " (" << i << ", " << j << "): analytic " << a << ", estimate " << estimate;
            unchecked_examples_.push_back(out.str());
          }
        }
        if (!(std::abs(a - fd) <= bound)) {  // also fails on NaN
          ++failed_;
          if (failed_ <= 20)
            ADD_FAILURE() << what_ << ", " << label << ", entry (" << i << ", " << j << "): analytic " << a
                          << ", finite difference " << fd << " (at twice the step " << t.coarse(i, j)
                          << "), |difference| " << std::abs(a - fd) << " > bound " << bound << " (estimate " << estimate
                          << ")";
        }
      }
  }

  /// d/dx of a scalar function of one variable.
  template <class F>
  void derivative(const std::string& label, const F& f, double x, double scale, double analytic) {
    jacobian(
        label, [&](const Eigen::VectorXd& v) { return Eigen::VectorXd::Constant(1, f(v[0])); },
        Eigen::VectorXd::Constant(1, x), Eigen::VectorXd::Constant(1, scale), Eigen::MatrixXd::Constant(1, 1, analytic));
  }

  /// Fixed-size convenience: the gradient (N) of f: R^N -> R, or the Jacobian (M × N) of
  /// g: R^N -> R^M (a Hessian when g is an analytic gradient).
  template <int N, class F, class Derived>
  void gradient(const std::string& label, const F& f, const Eigen::Matrix<double, N, 1>& x,
                const Eigen::Matrix<double, N, 1>& scales, const Eigen::MatrixBase<Derived>& analytic) {
    jacobian(
        label,
        [&](const Eigen::VectorXd& v) {
          return Eigen::VectorXd::Constant(1, f(Eigen::Matrix<double, N, 1>(v)));
        },
        Eigen::VectorXd(x), Eigen::VectorXd(scales), Eigen::MatrixXd(analytic.transpose()));
  }
  template <int N, class G, class Derived>
  void jacobianOf(const std::string& label, const G& g, const Eigen::Matrix<double, N, 1>& x,
                  const Eigen::Matrix<double, N, 1>& scales, const Eigen::MatrixBase<Derived>& analytic) {
    jacobian(
        label, [&](const Eigen::VectorXd& v) { return Eigen::VectorXd(g(Eigen::Matrix<double, N, 1>(v))); },
        Eigen::VectorXd(x), Eigen::VectorXd(scales), Eigen::MatrixXd(analytic));
  }

  /// Fails when nothing was checked or too many nonzero analytic entries were left unchecked.
  /// With ATSHIFT_FD_REPORT set in the environment it prints its counts.
  ::testing::AssertionResult notVacuous() const {
    const double fraction = nonzero_ > 0 ? static_cast<double>(uncheckedEntries()) / nonzero_ : 0.0;
    std::ostringstream summary;
    summary << what_ << ": " << compared_ << " entries compared, " << nonzero_ << " nonzero (and " << negligible_
            << " at rounding level), " << checked_
            << " checked, " << uncheckedEntries() << " unchecked (" << 100.0 * fraction << " %), " << failed_
            << " failed";
    if (std::getenv("ATSHIFT_FD_REPORT") != nullptr) {
      std::printf("%s\n", summary.str().c_str());
      for (const std::string& example : unchecked_examples_) std::printf("  unchecked: %s\n", example.c_str());
    }
    if (checked_ > 0 && fraction <= options_.max_unchecked_fraction) return ::testing::AssertionSuccess() << summary.str();
    ::testing::AssertionResult result = ::testing::AssertionFailure();
    result << summary.str() << (checked_ == 0 ? ": nothing checked" : ": too many unchecked entries");
    for (const std::string& example : unchecked_examples_) result << "\n  unchecked: " << example;
    return result;
  }

 private:
  std::string what_;
  DifferenceCheckOptions options_;
  int compared_ = 0, nonzero_ = 0, checked_ = 0, failed_ = 0, negligible_ = 0;
  std::vector<std::string> unchecked_examples_;
};

}  // namespace atshift::testing
