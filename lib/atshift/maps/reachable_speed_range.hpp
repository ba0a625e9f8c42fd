#pragma once
// The vehicle speeds at which a shift can be posed: both gears have their end points there
// (steady at road load, quasi-steady under a pedal), on the grade asked for.
#include <optional>
#include <utility>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/powertrain/powertrain.hpp"

namespace atshift {

/// Scanned in kReachableSpeedStep steps up to kReachableSpeedLimit: the longest run of
/// consecutive speeds at which both gears of `shift` have their end points (a lone point at a
/// crawl, with the converter near stall, does not hide the range above it); {lo, hi} [km/h], or
/// {0, 0} when there is none.
std::pair<double, double> reachableSpeedRange(const Powertrain& powertrain, const Shift& shift,
                                              const std::optional<double>& pedal, double grade_percent);

inline constexpr double kReachableSpeedStep = 0.25;    ///< [km/h]
inline constexpr double kReachableSpeedLimit = 150.0;  ///< [km/h]

/// `count` speeds spread over [lo, hi], a little inside its ends (from 5 % to 95 % of it); one,
/// the middle, when count is 1 or the range is a point.
std::vector<double> speedsAcross(double lo, double hi, int count);

}  // namespace atshift
