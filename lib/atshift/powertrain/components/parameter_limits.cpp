#include "atshift/powertrain/components/parameter_limits.hpp"

#include <stdexcept>

namespace atshift {
std::string checkLimit(double value, const ParameterLimit& limit) {
  const std::string unit = limit.unit[0] ? std::string(" ") + limit.unit : std::string();
  const bool above_lower = limit.lower_inclusive ? value >= limit.lower : value > limit.lower;
  if (!above_lower) {  // also NaN
    const std::string in_unit = limit.unit[0] ? std::string(" in ") + limit.unit : std::string();
    if (limit.lower == 0.0)
      return std::string("expected a ") + (limit.lower_inclusive ? "non-negative " : "positive ") +
             limit.quantity + in_unit + ", got " + formatNumber(value);
    return std::string("expected a ") + limit.quantity + (limit.lower_inclusive ? " >= " : " > ") +
           formatNumber(limit.lower) + unit + ", got " + formatNumber(value);
  }
  if (!(value <= limit.upper))
    return std::string(limit.quantity) + " " + formatNumber(value) + unit + " is absurd (above the upper limit " +
           formatNumber(limit.upper) + unit + ": " + limit.upper_reason + ")";
  return std::string();
}

void requireWithinLimit(double value, const ParameterLimit& limit, const char* item) {
  const std::string why = checkLimit(value, limit);
  if (!why.empty()) throw std::invalid_argument(std::string(item) + ": " + why);
}

}  // namespace atshift
