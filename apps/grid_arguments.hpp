#pragma once
// Command-line lists that span a grid of shifts (sweep, map): the shifts, the driver demands,
// grades and speeds, each item checked and a bad one named with its option.
#include <optional>
#include <string>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/powertrain/powertrain.hpp"
#include "commands.hpp"

namespace atshift::cli {

/// The help texts of the options shared by sweep and map.
inline constexpr const char* kShiftsHelp =
    "up (default: the adjacent upshifts), down (their downshifts), skip, all (every direct shift), or shifts FROM-TO, "
    "comma separated";
inline constexpr const char* kPedalHelp =
    "driver demands, comma separated: road (road load, steady ends; the default) and/or pedal positions in [0, 1] "
    "(quasi-steady ends)";

/// Comma-separated items, empty ones dropped.
std::vector<std::string> splitList(const std::string& text);

/// up (the adjacent upshifts), down (their reverse where it is a direct shift), skip (every
/// direct shift that skips a gear), all (every direct shift), or a list FROM-TO,...; InputError
/// naming `option` when it selects nothing or names a pair that is not a direct shift.
std::vector<const Shift*> selectShifts(const Powertrain& powertrain, const GearTable& table, const std::string& text,
                                       const char* option = "--shifts");

/// "road" (road load, steady ends) or pedal positions in [0, 1], comma separated.
std::vector<std::optional<double>> parsePedals(const std::string& text, const char* option = "--pedal");

/// Numbers, comma separated, each in `range` (InputError naming `option` and the item).
std::vector<double> parseNumbers(const std::string& text, const char* option, const OptionRange& range);

}  // namespace atshift::cli
