#pragma once
// The control-history CSV file (docs/formats.md §4): a header "t,u_f,<element name>,..." and
// one row per sample, times strictly increasing from t >= 0; every value finite, the fuel in
// [0, fuel_max] and each element torque within that element's capacity (the limits the
// built-in profile obeys too). Or, for elements with actuators, "t,u_f,<element>_pressure,...":
// pressure commands in bar, each within [0, p_max] (ControlHistory::pressure_commands); one file
// holds torques or pressure commands, not both. Read into a ControlHistory
// (simulation/control_history.hpp).

#include <limits>
#include <string>

#include "atshift/gearbox/gearbox.hpp"
#include "atshift/simulation/control_history.hpp"

namespace atshift {

/// Throws InputError naming the file, the line and the column.
ControlHistory readControlHistoryCsv(const std::string& path, const Gearbox& gearbox,
                                     double fuel_max = std::numeric_limits<double>::infinity());

}  // namespace atshift
