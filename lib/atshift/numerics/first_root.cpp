#include "atshift/numerics/first_root.hpp"

#include <cmath>
#include <limits>

namespace atshift {

double firstRootFromBelow(const std::function<double(double)>& r, double lo, double hi, double tolerance, int samples) {
  double a = lo, ra = r(lo), b = hi;
  if (!std::isfinite(ra)) return std::numeric_limits<double>::quiet_NaN();
  bool bracketed = ra == 0.0;
  for (int i = 1; i <= samples && !bracketed; ++i) {
    const double w = lo + (hi - lo) * i / samples;
    const double rw = r(w);
    if (!std::isfinite(rw)) return std::numeric_limits<double>::quiet_NaN();
    if ((ra < 0.0) != (rw < 0.0) || rw == 0.0) {
      b = w;
      bracketed = true;
    } else {
      a = w;
      ra = rw;
    }
  }
  if (!bracketed) return std::numeric_limits<double>::quiet_NaN();
  double root = ra == 0.0 ? a : 0.5 * (a + b);
  for (int it = 0; it < 200 && ra != 0.0; ++it) {
    root = 0.5 * (a + b);
    const double rm = r(root);
    if (rm == 0.0 || (b - a) < tolerance * root) break;
    if ((rm < 0.0) == (ra < 0.0)) {
      a = root;
      ra = rm;
    } else {
      b = root;
    }
  }
  return root;
}

}  // namespace atshift
