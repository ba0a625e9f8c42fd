#include "atshift/numerics/cubic_spline.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "atshift/core/format_number.hpp"


namespace atshift {

std::string CubicSpline::checkTable(const std::vector<double>& x, const std::vector<double>& y,
                                    int* bad_index, bool* bad_in_y) {
  int index = -1;
  bool in_y = false;
  std::string why;
  if (x.size() != y.size()) {
    why = "the two lists must have the same length, got " + std::to_string(x.size()) +
          " abscissae and " + std::to_string(y.size()) + " values";
  } else if (x.size() < kMinPoints) {
    why = "expected at least " + std::to_string(kMinPoints) + " points, got " +
          std::to_string(x.size());
  } else {
    for (std::size_t i = 0; i < x.size() && why.empty(); ++i) {
      if (!std::isfinite(x[i])) {
        index = static_cast<int>(i);
        why = "abscissa " + std::to_string(i) + " is not a finite number";
      } else if (!std::isfinite(y[i])) {
        index = static_cast<int>(i);
        in_y = true;
        why = "value " + std::to_string(i) + " is not a finite number";
      } else if (i > 0 && !(x[i] > x[i - 1])) {
        index = static_cast<int>(i);
        why = "abscissae must be strictly increasing, but entry " + std::to_string(i) + " (" +
              formatNumber(x[i]) + ") is not greater than entry " + std::to_string(i - 1) + " (" +
              formatNumber(x[i - 1]) + ")";
      }
    }
  }
  if (bad_index) *bad_index = index;
  if (bad_in_y) *bad_in_y = in_y;
  return why;
}

CubicSpline::CubicSpline(std::vector<double> x, std::vector<double> y, std::string name)
    : x_(std::move(x)), y_(std::move(y)), name_(std::move(name)) {
  const std::string why = checkTable(x_, y_);
  if (!why.empty()) throw std::invalid_argument(name_ + ": " + why);

  const std::size_t n = x_.size();
  const std::size_t intervals = n - 1;
  std::vector<double> h(intervals), slope(intervals);
  for (std::size_t i = 0; i < intervals; ++i) {
    h[i] = x_[i + 1] - x_[i];
    slope[i] = (y_[i + 1] - y_[i]) / h[i];
  }
  // Knot curvatures M (natural ends: M_0 = M_{n-1} = 0). The interior system is symmetric,
  // strictly diagonally dominant tridiagonal: the Thomas algorithm is stable without pivoting.
  std::vector<double> m(n, 0.0);
  if (n > 2) {
    const std::size_t k = n - 2;  // unknowns M_1..M_{n-2}
    std::vector<double> diag(k), upper(k), rhs(k);
    for (std::size_t j = 0; j < k; ++j) {
      const std::size_t i = j + 1;
      diag[j] = 2.0 * (h[i - 1] + h[i]);
      upper[j] = h[i];
      rhs[j] = 6.0 * (slope[i] - slope[i - 1]);
    }
    for (std::size_t j = 1; j < k; ++j) {  // elimination; lower[j] = h[j] = upper[j-1]
      const double factor = h[j] / diag[j - 1];
      diag[j] -= factor * upper[j - 1];
      rhs[j] -= factor * rhs[j - 1];
    }
    m[k] = rhs[k - 1] / diag[k - 1];
    for (std::size_t j = k - 1; j-- > 0;) m[j + 1] = (rhs[j] - upper[j] * m[j + 2]) / diag[j];
  }
  b_.resize(intervals);
  c_.resize(intervals);
  d_.resize(intervals);
  for (std::size_t i = 0; i < intervals; ++i) {
    b_[i] = slope[i] - h[i] * (2.0 * m[i] + m[i + 1]) / 6.0;
    c_[i] = 0.5 * m[i];
    d_[i] = (m[i + 1] - m[i]) / (6.0 * h[i]);
  }
}

void CubicSpline::throwOutOfRange(double x) const {
  throw std::domain_error(name_ + ": query " + formatNumber(x) + " is outside the table [" +
                          formatNumber(x_.front()) + ", " + formatNumber(x_.back()) +
                          "] (no extrapolation during simulation)");
}

Derivatives1D CubicSpline::evaluate(double x, TableBounds bounds) const {
  if (bounds == TableBounds::Check && !inRange(x)) throwOutOfRange(x);  // NaN fails inRange
  // Interval i with x_i <= x < x_{i+1}; queries beyond the ends use the end intervals.
  const std::size_t last = x_.size() - 2;
  std::size_t i = 0;
  if (x >= x_.back()) {
    i = last;
  } else if (x > x_.front()) {
    i = static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin()) - 1;
  }
  const double t = x - x_[i];
  Derivatives1D out;
  out.value = y_[i] + t * (b_[i] + t * (c_[i] + t * d_[i]));
  out.first = b_[i] + t * (2.0 * c_[i] + 3.0 * t * d_[i]);
  out.second = 2.0 * c_[i] + 6.0 * t * d_[i];
  return out;
}

}  // namespace atshift
