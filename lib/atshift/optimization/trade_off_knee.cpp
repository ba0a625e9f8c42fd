#include "atshift/optimization/trade_off_knee.hpp"

#include <algorithm>
#include <cmath>

namespace atshift {

int frontKnee(const std::vector<double>& durations, const std::vector<double>& jerk_integrals) {
  if (durations.empty()) return 0;
  const double T0 = durations.front(), T1 = durations.back();
  const double A0 = jerk_integrals.front(), A1 = jerk_integrals.back();
  int knee = 0;
  double best = -1.0;
  for (std::size_t i = 0; i < durations.size(); ++i) {
    const double x = (durations[i] - T0) / std::max(T1 - T0, 1e-12);
    const double y = (jerk_integrals[i] - A1) / std::max(A0 - A1, 1e-12);
    const double distance = (1.0 - x - y) / std::sqrt(2.0);  // below the chord from (0, 1) to (1, 0)
    if (distance > best) {
      best = distance;
      knee = static_cast<int>(i);
    }
  }
  return knee;
}

}  // namespace atshift
