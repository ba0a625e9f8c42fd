#pragma once
// The atshift subcommands. Each register* function adds one subcommand to the app and, when
// that subcommand is chosen, sets `run` to the action to perform after parsing.
//
// Exit status: see cli.hpp.
//
// Numeric options are checked before any file is read, each failure an InputError naming the
// option ("command line: --step: expected ..., got nan"): CLI11 accepts nan, inf and
// overflowing numbers (strtold), so every option states its finite range here.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "atshift/powertrain/components/parameter_limits.hpp"

namespace atshift::cli {

using Action = std::function<int()>;

void registerRatios(CLI::App& app, Action& run);
void registerCheck(CLI::App& app, Action& run);
void registerFit(CLI::App& app, Action& run);
void registerOperatingPoint(CLI::App& app, Action& run);
void registerSimulate(CLI::App& app, Action& run);
void registerOptimize(CLI::App& app, Action& run);
void registerPareto(CLI::App& app, Action& run);
void registerSweep(CLI::App& app, Action& run);
void registerMap(CLI::App& app, Action& run);

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitInvalidInput = 2;
constexpr int kExitNotConverged = 3;
/// A command stopped by SIGINT/SIGTERM exits with 128 + the signal number (130, 143), as a
/// shell reports a process killed by it.
constexpr int kExitInterruptedBase = 128;

/// After a clean stop on SIGINT/SIGTERM (core/interrupt.hpp): one line on stderr saying what
/// was stopped and what is on disk; returns 128 + the signal.
int reportInterrupted(const std::string& what);

/// The range a numeric option must lie in: `lower` (inclusive or not) to `upper` (inclusive).
struct OptionRange {
  double lower;
  bool lower_inclusive;
  double upper;
  const char* unit;  ///< as written in messages ("s", "km/h", "%")
};

/// Throws InputError("command line", 0, option, ...) unless `value` is finite and in `range`;
/// the message gives the range and the value as written by the user (nan, inf, 1e+30).
void checkOption(double value, const char* option, const OptionRange& range);

/// A number as a message shows it: "%g" (nan, inf, 1e+30).
std::string numberText(double value);

/// Shared ranges, the same as steadyOperatingPoint's (operating_point.hpp) and
/// parameter_limits.hpp's road grade.
inline constexpr OptionRange kVehicleSpeedKmh{0.0, false, 500.0, "km/h"};
inline constexpr OptionRange kGradePercent{limits::kGradePercent.lower, true, limits::kGradePercent.upper, "%"};
inline constexpr OptionRange kPedal{limits::kPedal.lower, true, limits::kPedal.upper, ""};

}  // namespace atshift::cli
