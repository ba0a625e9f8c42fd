#pragma once
// Command-line arguments that name shifts: "--shift FROM-TO", or the powertrain's scenarios.
#include <string>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/powertrain/powertrain.hpp"

namespace atshift::cli {

/// The upshift FROM-TO of the powertrain's gearbox; InputError naming --shift otherwise.
const Shift& parseShift(const Powertrain& powertrain, const GearTable& table, const std::string& text);

struct ShiftCase {
  const Shift* shift;
  double speed_kmh;
  std::string label;  ///< "1-2" or, for several cases, "1-2-6kmh"
};

/// --shift with --speed-kmh, or every scenario of the file when --shift is empty.
std::vector<ShiftCase> shiftCases(const Powertrain& powertrain, const GearTable& table, const std::string& shift,
                                  double speed_kmh, bool speed_given);

}  // namespace atshift::cli
