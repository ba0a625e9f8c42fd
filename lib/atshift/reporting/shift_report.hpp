#pragma once
// Writing shift solutions for users: trajectory CSV, summary JSON and PNG plots like the
// paper's Figures 6–11 (controls; states with w_in and w_out; input torque and vehicle
// acceleration; the time/jerk front), and the loads (drive-shaft torque with its limit, tooth
// forces, output speed). Every file is written to a temporary name and renamed.

#include <string>
#include <vector>

#include "atshift/reporting/gnuplot_plot.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/optimization/shift_result.hpp"

namespace atshift {

void writeShiftTrajectoryCsv(const std::string& path, const ShiftProblem& problem, const ShiftSolution& solution);
/// The keys every summary of a shift opens with: shift, speed_kmh, grade_percent, type, skip, pedal
/// (null at road load); both controls' summaries write them so.
void writeShiftKeys(JsonWriter& json, const ShiftProblem& problem);
/// `key` as an object of `values` by name.
void writeNamedValues(JsonWriter& json, const char* key, const std::vector<NamedValue>& values);
/// The summary object of one torque-controlled result (status, objective, duration, jerk,
/// energies, peaks, iterations, timings, N, M), written as the current JSON value.
void writeShiftSummary(JsonWriter& json, const ShiftResult& result);
/// The `loads` object of a summary (shift_loads.hpp): the peak drive-shaft torque, every element's
/// and every gearset's peak, each with its time and its limit, and the output speed's drop and range.
void writeShiftLoads(JsonWriter& json, const ShiftProblem& problem, const ShiftLoads& loads);
/// front.csv of a front under either control.
void writeFrontCsv(const std::string& path, const ShiftFront& front);
/// front.csv of any front: point, duration_s, jerk_integral, status, compromise (1 at the compromise).
void writeFrontCsv(const std::string& path, const std::vector<double>& durations, const std::vector<double>& jerk_integrals,
                   const std::vector<std::string>& statuses, int compromise);

/// Plots of one or several solutions (overlaid, labelled), written as
/// <prefix>controls.png, <prefix>states.png, <prefix>torque_acceleration.png. `csv` are the
/// trajectory files of the solutions; `markers` are events drawn on every panel (the
/// synchronisation times). Returns the files written (none without gnuplot).
std::vector<std::string> plotShiftSolutions(const std::string& prefix, const ShiftProblem& problem,
                                            const std::vector<std::string>& csv, const std::vector<std::string>& labels,
                                            const std::vector<PlotMarker>& markers = {});
/// <path> (PNG) of the front: jerk integral against duration, compromise marked.
bool plotFront(const std::string& png, const std::string& front_csv, const std::string& title);

}  // namespace atshift
