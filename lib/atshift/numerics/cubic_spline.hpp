#pragma once
// CubicSpline: a natural cubic spline through a table (x_i, y_i), i = 0..n−1.
//
// The powertrain tables (full-load curve, MP1000, torque ratio; docs/formats.md §3.4) must be
// interpolated with a twice continuously differentiable curve, because the optimiser uses
// exact second derivatives. The natural cubic spline is the C2 piecewise cubic through the
// points with s''(x_0) = s''(x_{n−1}) = 0; it is found once, at construction, by solving
// the tridiagonal system for the knot curvatures M_i = s''(x_i) (h_i = x_{i+1} − x_i):
//
//     h_{i−1} M_{i−1} + 2 (h_{i−1} + h_i) M_i + h_i M_{i+1}
//         = 6 ((y_{i+1} − y_i)/h_i − (y_i − y_{i−1})/h_{i−1}),   i = 1..n−2,
//
// and stored as per-interval coefficients, s(x) = a_i + b_i t + c_i t² + d_i t³ with
// t = x − x_i on [x_i, x_{i+1}]. An evaluation is a binary search plus a Horner step: it
// allocates nothing.
//
// Contract of a table (checked on construction; checkTable() gives the reason):
//   * x and y have the same length, at least kMinPoints = 2 (two points give the straight
//     line, which is the natural spline through them);
//   * every entry is finite;
//   * x is strictly increasing.
//
// Queries: inRange(x) is x_0 <= x <= x_{n−1}. evaluate(x) (TableBounds::Check) throws
// std::domain_error outside the range, for simulation. evaluateUnchecked(x)
// (TableBounds::Extend) continues the first / last interval's cubic beyond the ends, for the
// optimiser, where the range is a bound and the iterate may still step outside it. Beyond
// the ends the extension is a cubic, not a line: it stays C2 at the end knot but grows fast,
// which is why it must never be used to answer a simulation query.

#include <string>
#include <vector>

#include "atshift/numerics/derivatives.hpp"

namespace atshift {

class CubicSpline {
 public:
  static constexpr std::size_t kMinPoints = 2;

  /// Builds the spline; `name` labels the table in error messages (e.g.
  /// "torque_converter.mp1000"). Throws std::invalid_argument when the table breaks the
  /// contract above.
  CubicSpline(std::vector<double> x, std::vector<double> y, std::string name = "table");

  /// Why (x, y) is not a valid table, or an empty string when it is. `bad_index` receives
  /// the index of the offending entry of x (or of y when `bad_in_y` is set), or -1 when the
  /// problem is with the table as a whole (lengths).
  static std::string checkTable(const std::vector<double>& x, const std::vector<double>& y,
                                int* bad_index = nullptr, bool* bad_in_y = nullptr);

  bool inRange(double x) const { return x >= x_.front() && x <= x_.back(); }
  double xMin() const { return x_.front(); }
  double xMax() const { return x_.back(); }
  std::size_t size() const { return x_.size(); }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }
  const std::string& name() const { return name_; }

  /// s(x), s'(x), s''(x). With TableBounds::Check a query outside [xMin, xMax] (or NaN)
  /// throws std::domain_error; with TableBounds::Extend the end cubics are continued.
  Derivatives1D evaluate(double x, TableBounds bounds = TableBounds::Check) const;
  Derivatives1D evaluateUnchecked(double x) const { return evaluate(x, TableBounds::Extend); }

  /// s(x) alone, same bound handling.
  double value(double x, TableBounds bounds = TableBounds::Check) const {
    return evaluate(x, bounds).value;
  }

 private:
  [[noreturn]] void throwOutOfRange(double x) const;

  std::vector<double> x_, y_;
  std::vector<double> b_, c_, d_;  ///< per interval (size n−1); a_i = y_i
  std::string name_;
};

}  // namespace atshift
