#pragma once
// Result files of a shift under pressure control (ActuatedShiftOptimizer, docs/model.md §19):
//   trajectory.csv  the solution at the nodes of every phase, on the shift's clock: the phase, the
//                   fuel, per channel element its command, pressure, capacity, torque and slip, and
//                   the speeds, the turbine torque, the acceleration and the jerk
//   commands.csv    the optimal commands as a control history that `simulate --controls` replays
//                   (docs/formats.md §4): t,u_f,<element>_pressure,... with two rows per jump
//   summary.json    status, the phases' switch times, the replay's check and the figures
//   pressures.png, controls.png, states.png  the pictures

#include <string>
#include <vector>

#include "atshift/io/json_writer.hpp"
#include "atshift/optimization/actuated_shift_optimizer.hpp"
#include "atshift/optimization/shift_result.hpp"

namespace atshift {

void writeActuatedTrajectoryCsv(const std::string& path, const ActuatedShiftProblem& problem,
                                const ActuatedShiftSolution& solution);
/// Piecewise-constant commands as a piecewise-linear history: each interval's commands at its
/// start and again kJumpTime before its end, then the last interval's at the shift's end.
void writeActuatedCommandsCsv(const std::string& path, const ActuatedShiftProblem& problem,
                              const ActuatedShiftSolution& solution);
/// The summary object of one pressure-controlled result, written as the current JSON value.
void writeActuatedSummary(JsonWriter& json, const ShiftResult& result);
/// prefix + pressures.png, controls.png and states.png from trajectory.csv; the names written.
std::vector<std::string> plotActuatedShift(const std::string& prefix, const ActuatedShiftProblem& problem,
                                           const std::string& trajectory_csv, const ActuatedShiftSolution& solution);

/// The time commands.csv leaves for a jump [s].
constexpr double kJumpTime = 1e-8;

}  // namespace atshift
