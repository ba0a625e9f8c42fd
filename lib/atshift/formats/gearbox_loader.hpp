#pragma once
// Loading and validating gearbox files (docs/formats.md §2, format atshift-gearbox/1).
//
// Every check listed in docs/formats.md §1–§2 is made on load; each failure is an InputError
// naming the file, the line, the item and what was expected. The per-gear checks (exactly one
// degree of freedom, independent locks, a turning output) use the kinematic analysis of
// gear_kinematics.hpp and report the rank found.

#include <string>

#include "atshift/gearbox/gearbox.hpp"

namespace atshift {

/// Reads, parses and validates a gearbox file.
Gearbox loadGearbox(const std::string& path);

/// Parses and validates gearbox text; `file_label` names it in messages.
Gearbox parseGearbox(const std::string& yaml_text, const std::string& file_label);

}  // namespace atshift
