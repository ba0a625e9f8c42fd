#pragma once
// Loading and validating powertrain files (docs/formats.md §3, format
// atshift-powertrain/1).
//
// Checked on load, each failure an InputError naming the file, the line, the item (a dotted
// path such as "vehicle.mass" or "engine.max_torque.rpm[3]") and what was expected:
//   * the format string, every required key, no unknown or duplicate keys (at every level);
//   * every number finite and within parameter_limits.hpp (physical lower bounds, documented
//     sanity upper bounds: a 1e30 kg vehicle or a zero wheel radius is rejected by name);
//   * engine: whole number of cylinders 1..32, friction exactly three coefficients,
//     speed_range_rpm exactly [lowest, highest] with lowest < highest, full-load table
//     covering the speed range;
//   * tables (max_torque, mp1000, torque_ratio): equally long lists of at least 2 finite
//     entries, strictly increasing abscissae (cubic_spline.hpp);
//   * gearbox: the named file exists (resolved relative to the powertrain file unless
//     absolute) and loads as a valid gearbox (its own errors name the gearbox file);
//   * scenarios: shift is [from, to], gears of that gearbox forming an upshift as
//     gear_table.hpp defines it (consecutive in the gear table, both forward, ratio > 0);
//     speed_kmh in (0, 500].

#include <string>

#include "atshift/powertrain/powertrain.hpp"

namespace atshift {

/// Reads, parses and validates a powertrain file and the gearbox file it names (with
/// loadGearbox, whose errors name the gearbox file).
Powertrain loadPowertrain(const std::string& path);

/// Parses and validates powertrain text; `file_label` names it in messages (and becomes
/// Powertrain::source_file), and a relative `gearbox:` path is resolved against `base_dir`
/// ("" for the working directory). loadPowertrain(path) is parsePowertrain of the file's text
/// with the file's directory as base_dir.
Powertrain parsePowertrain(const std::string& yaml_text, const std::string& file_label,
                           const std::string& base_dir);

}  // namespace atshift
