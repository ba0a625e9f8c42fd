#pragma once
// The project's one rule for judging an analytic derivative against central differences, entry
// by entry, each entry against its own error estimate; a check that resolves too few entries
// fails instead of passing vacuously. The test suite judges every derivative with it
// (tests/support/finite_difference.hpp), and checkStageFunction (stage_function_check.hpp)
// applies it to a user's model. It lives in the OCP layer because a StageFunction is what a
// user writes derivatives for; nothing in it knows a model.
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
// and is compared like a zero entry. A check is vacuous when nothing was checked or when more
// than max_unchecked_fraction of the nonzero entries were unchecked. Zero analytic entries are
// compared too: their differences must vanish within the estimate.
//
// The older form, |analytic − FD| ≤ tol·(1 + |analytic|), left every entry below about tol
// unchecked (a road-load curvature of 1e-8 changed a hundredfold passed it). Here such an
// entry is resolved down to its row's round-off, eps·M_i/h_j.

#include <Eigen/Core>
#include <functional>

namespace atshift::ocp {

struct DifferenceCheckOptions {
  /// h_j = relative_step·s_j for D1, half of it for D2. Chosen against 3e-5 and 1e-5 on the
  /// test suite: the largest step keeps the round-off floor (eps·M/h ≈ 2e-12·M/s) lowest, so the
  /// fewest small entries go unchecked, while its truncation error is estimated, not assumed.
  double relative_step = 1e-4;
  /// c: D2's error is about estimate/3 when the truncation is O(h²) and at most 2× the
  /// estimate across a knot of a cubic table: c = 4 covers both with margin.
  double estimate_factor = 4.0;
  /// Relative floor of the bound. It covers the one way |D1 − D2| underestimates: when D2's
  /// smooth O(h²) error and a table knot's error cancel in the difference (seen once in the
  /// test suite: a spline slope 0.01 rpm from a knot, error 1.1e-8 = 3.6e-9 relative, against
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
  /// A check is vacuous when more than this fraction of the nonzero analytic entries is unchecked.
  double max_unchecked_fraction = 0.02;
};

/// The two central differences of f: R^n -> R^m at x and the error estimate of the finer one,
/// entry by entry (the rule above).
struct DifferenceTable {
  Eigen::MatrixXd fine;       ///< D2, step h_j/2: the finite-difference derivative (m × n)
  Eigen::MatrixXd coarse;     ///< D1, step h_j
  Eigen::MatrixXd estimate;   ///< |D1 − D2| + roundoff_factor·eps·M_i/h_j
  Eigen::VectorXd magnitude;  ///< M_i
};

using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

/// `scales`: each variable's typical magnitude (> 0). `term_magnitudes` (optional, m entries):
/// the size of the terms each f_i is summed from, when the caller knows it better than the
/// estimate M_i (f_i a sum that cancels). Throws std::invalid_argument on a scale that is not
/// positive, a size that does not match, or an f whose size changes between evaluations.
DifferenceTable centralDifferences(const VectorFunction& f, const Eigen::VectorXd& x, const Eigen::VectorXd& scales,
                                   const DifferenceCheckOptions& options = {},
                                   const Eigen::VectorXd& term_magnitudes = Eigen::VectorXd());

/// How far the comparison of one entry can see (the rule above).
enum class EntryResolution {
  Zero,        ///< the analytic entry is 0 (its difference must vanish within the estimate)
  Negligible,  ///< nonzero at the rounding level of its row: compared like a zero
  Checked,     ///< a relative error of `resolution` would fail
  Unchecked,   ///< the estimate is too large to tell: counts against the check's coverage
};

struct EntryJudgement {
  double bound = 0.0;  ///< estimate_factor·estimate + relative_tolerance·|analytic|
  bool passed = false; ///< |analytic − FD| ≤ bound (false on NaN)
  EntryResolution resolution = EntryResolution::Zero;
};

/// Judges analytic entry (i, j) against table (variable j's typical magnitude `scale`).
EntryJudgement judgeEntry(const DifferenceTable& table, Eigen::Index i, Eigen::Index j, double analytic, double scale,
                          const DifferenceCheckOptions& options);

}  // namespace atshift::ocp
