#include "atshift/maps/reachable_speed_range.hpp"

#include "atshift/powertrain/operating_point.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"

namespace atshift {

std::pair<double, double> reachableSpeedRange(const Powertrain& pt, const Shift& shift, const std::optional<double>& pedal,
                                              double grade_percent) {
  double lo = 0.0, hi = 0.0, run_lo = 0.0;
  for (int k = 1; k * kReachableSpeedStep <= kReachableSpeedLimit; ++k) {
    const double v = k * kReachableSpeedStep;
    bool both = true;
    try {
      for (int gear : {shift.from, shift.to}) {
        if (pedal) quasiSteadyOperatingPoint(pt, gear, v, pedalFuel(pt, *pedal), grade_percent);
        else steadyOperatingPoint(pt, gear, v, grade_percent);
      }
    } catch (const NoSteadyOperatingPoint&) {
      both = false;
    }
    if (!both) {
      run_lo = 0.0;
      continue;
    }
    if (run_lo == 0.0) run_lo = v;
    if (lo == 0.0 || v - run_lo > hi - lo) {
      lo = run_lo;
      hi = v;
    }
  }
  return {lo, hi};
}

std::vector<double> speedsAcross(double lo, double hi, int count) {
  if (count <= 1 || !(hi > lo)) return {0.5 * (lo + hi)};
  std::vector<double> v;
  for (int i = 0; i < count; ++i) v.push_back(lo + (hi - lo) * (0.05 + 0.9 * i / (count - 1)));
  return v;
}

}  // namespace atshift
