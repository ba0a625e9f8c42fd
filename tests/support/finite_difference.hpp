#pragma once
// The one finite-difference checker of the test suite, as GoogleTest assertions: every entry of
// an analytic Jacobian (or Hessian, as the Jacobian of an analytic gradient) is judged against
// its own error estimate by the library's rule (lib/atshift/ocp/central_differences.hpp, which
// states it: two central differences D1 at h and D2 at h/2, per-entry bounds, entries counted
// as checked, unchecked or at rounding level), and a check that resolves too few entries fails
// instead of passing vacuously (notVacuous()).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "atshift/ocp/central_differences.hpp"

namespace atshift::testing {

using ocp::DifferenceCheckOptions;
using ocp::DifferenceTable;

/// The two central differences of f (any callable from an Eigen::VectorXd to something
/// convertible to one) at x and their error estimates: ocp::centralDifferences.
template <class F>
DifferenceTable centralDifferences(const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& scales,
                                   const DifferenceCheckOptions& options = {},
                                   const Eigen::VectorXd& term_magnitudes = Eigen::VectorXd()) {
  return ocp::centralDifferences([&f](const Eigen::VectorXd& v) -> Eigen::VectorXd { return f(v); }, x, scales,
                                 options, term_magnitudes);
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
    for (Eigen::Index j = 0; j < analytic.cols(); ++j)
      for (Eigen::Index i = 0; i < analytic.rows(); ++i) {
        const double a = analytic(i, j);
        const ocp::EntryJudgement verdict = ocp::judgeEntry(t, i, j, a, scales[j], options_);
        ++compared_;
        if (verdict.resolution == ocp::EntryResolution::Negligible) {
          ++negligible_;
        } else if (verdict.resolution != ocp::EntryResolution::Zero) {
          ++nonzero_;
          if (verdict.resolution == ocp::EntryResolution::Checked) {
            ++checked_;
          } else if (unchecked_examples_.size() < 10) {
            std::ostringstream out;
            out << label << " (" << i << ", " << j << "): analytic " << a << ", estimate " << t.estimate(i, j);
            unchecked_examples_.push_back(out.str());
          }
        }
        if (!verdict.passed) {
          ++failed_;
          if (failed_ <= 20)
            ADD_FAILURE() << what_ << ", " << label << ", entry (" << i << ", " << j << "): analytic " << a
                          << ", finite difference " << t.fine(i, j) << " (at twice the step " << t.coarse(i, j)
                          << "), |difference| " << std::abs(a - t.fine(i, j)) << " > bound " << verdict.bound
                          << " (estimate " << t.estimate(i, j) << ")";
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
