#pragma once
// What `optimize` and `pareto` share: their options and the solver options made from them; how
// a solution is written is the reporting layer's (reporting/shift_solution_files.hpp).
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/optimization/solve_shift.hpp"
#include "atshift/reporting/shift_solution_files.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"

namespace atshift::cli {

struct ShiftCommandOptions {
  std::string powertrain, shift, out, objective = "min-time", ipopt_options, end = "steady", stages = "auto";
  std::string actuators;  ///< "pressure", "ideal", or empty: pressure where the gearbox has actuators
  double settle = 0.0;
  CLI::Option* settle_option = nullptr;
  double speed_kmh = 0.0, grade = 0.0, duration = 0.0, pedal = 0.0;
  int intervals = 50, substeps = 0, points = 8, ipopt_print = 0, max_iterations = 3000;
  double jerk_tolerance = 1e-4;
  bool no_plots = false;
  bool no_load_limits = false;  ///< --no-load-limits: the files' load limits dropped (the paper's problem)
  CLI::Option* speed_option = nullptr;
  CLI::Option* grade_option = nullptr;
  CLI::Option* pedal_option = nullptr;
  CLI::Option* substeps_option = nullptr;
};

/// The powertrain file, without its load limits under --no-load-limits.
Powertrain loadShiftPowertrain(const ShiftCommandOptions& o);

/// The command-line options of both commands (not --objective, --duration, --points).
void addShiftCommandOptions(CLI::App* command, ShiftCommandOptions& o);

/// The cases to run: --shift with --speed-kmh, or the file's scenarios, with --grade and --pedal.
std::vector<ShiftCase> shiftCases(const Powertrain& powertrain, const GearTable& table, const ShiftCommandOptions& o);

/// The case's shift problem (its steady or quasi-steady points found, or the domain error
/// about the powertrain file).
ShiftProblem shiftProblem(const Powertrain& powertrain, const ShiftCase& c, const ShiftCommandOptions& o);

/// "power-on downshift", with ", skip" for a skip shift (for the printed lines).
std::string typeText(const ShiftProblem& problem);

/// The solver options, each option checked (InputError naming it).
ShiftSolveOptions solveOptions(const ShiftCommandOptions& o);

/// --actuators as a control: pressure, ideal (torque control, the paper's) or, not given, Auto
/// (pressure where the gearbox has actuators). InputError naming --actuators for another value.
ShiftControl controlOption(const std::string& actuators);

/// The request of `optimize` and `pareto`: --objective, --duration, --actuators and the solver
/// options, each checked (InputError naming it).
ShiftRequest shiftRequest(const ShiftCommandOptions& o);

/// A ShiftRequestError (solve_shift.hpp) as the InputError naming the option of its item
/// ("--duration", "--actuators", ...).
InputError commandLineError(const ShiftRequestError& e);

/// `call()`, with a ShiftRequestError turned into commandLineError and a DomainError into an
/// InputError about the powertrain file.
template <class Call>
decltype(auto) aboutRequest(const Powertrain& powertrain, Call&& call) {
  try {
    return aboutPowertrainFile(powertrain, std::forward<Call>(call));
  } catch (const ShiftRequestError& e) {
    throw commandLineError(e);
  }
}

/// --out, or --out/<case> when several cases run; created.
std::string caseDirectory(const ShiftCommandOptions& o, const ShiftCase& c, std::size_t cases);

}  // namespace atshift::cli
