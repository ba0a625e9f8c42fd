#include "atshift/simulation/control_history.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "atshift/core/input_error.hpp"

namespace atshift {

int ControlHistory::columnOf(int element) const {
  for (std::size_t k = 0; k < elements.size(); ++k)
    if (elements[k] == element) return 1 + static_cast<int>(k);
  return -1;
}

void ControlHistory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> out) const {
  const int n = static_cast<int>(times.size());
  if (n == 1 || t <= times.front()) { out = values.row(0).transpose(); return; }
  if (t >= times.back()) { out = values.row(n - 1).transpose(); return; }
  // Binary search for the interval [times[i], times[i+1]) holding t.
  int lo = 0, hi = n - 1;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    (times[mid] <= t ? lo : hi) = mid;
  }
  if (zero_order_hold) {
    out = values.row(lo).transpose();
    return;
  }
  const double w = (t - times[lo]) / (times[hi] - times[lo]);
  for (int c = 0; c < columns(); ++c) out[c] = (1.0 - w) * values(lo, c) + w * values(hi, c);
}

double ControlHistory::nextJump(double t) const {
  if (!zero_order_hold) return std::numeric_limits<double>::infinity();
  const double past = t + 1e-12 * std::max(1.0, std::abs(t));
  const auto next = std::upper_bound(times.begin(), times.end(), past);
  return next == times.end() ? std::numeric_limits<double>::infinity() : *next;
}

}  // namespace atshift
