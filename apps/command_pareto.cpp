// atshift pareto POWERTRAIN [--shift 1-2 --speed-kmh 6] --points K [--actuators pressure|ideal] --out DIR
// The paper's time/jerk trade-off front (its §3): min T, the end of the front, min A between;
// under pressure control (a gearbox with actuators) the same, each point a shift of fill, torque
// and inertia phases.
// Without --shift, the scenarios of the powertrain file are run, each in DIR/<shift>-<speed>kmh/.
// Exit status 3 when any solve did not converge (its status is in summary.json).
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/solve_shift.hpp"
#include "atshift/reporting/shift_solution_files.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"
#include "shift_command_options.hpp"

namespace atshift::cli {
namespace {

/// The paper's Table 2 and 3 from the torque-controlled fronts: min T, the compromise and min A.
void printPaperTable(const std::vector<std::pair<std::string, ShiftFront>>& rows) {
  std::printf("\n%-12s %-11s %10s %10s %12s  %s\n", "shift", "solution", "duration", "sync", "jerk",
              "energy dissipated per element [J]");
  for (const auto& [label, f] : rows) {
    if (f.points.empty()) continue;
    const std::pair<const char*, const ShiftResult*> lines[] = {
        {"min T", &f.points.front()}, {"compromise", &f.points[f.compromise]}, {"min A", &f.points.back()}};
    for (const auto& [name, s] : lines) {
      std::string energies;
      for (const NamedValue& e : s->metrics.dissipated_energy) {
        char cell[48];
        std::snprintf(cell, sizeof cell, "%s%s %.1f", energies.empty() ? "" : ", ", e.name.c_str(), e.value);
        energies += cell;
      }
      std::printf("%-12s %-11s %9.5fs %9.5fs %12.4g  %s\n", label.c_str(), name, s->timing.duration, s->timing.sync,
                  s->metrics.jerk_integral, energies.c_str());
    }
    const ShiftResult& t = f.points.front();
    const ShiftResult& c = f.points[f.compromise];
    std::printf("%-12s compromise: duration %+.2f %%, jerk %+.1f %% against min T (paper: +0.22 %%/-64.7 %% for 1-2, +4 %%/-55.9 %% for 4-5)\n",
                label.c_str(), 100.0 * (c.timing.duration / t.timing.duration - 1.0),
                100.0 * (c.metrics.jerk_integral / t.metrics.jerk_integral - 1.0));
  }
}

int runPareto(const ShiftCommandOptions& o) {
  const ShiftRequest request = shiftRequest(o);  // the command line first, then the files
  const Powertrain pt = loadShiftPowertrain(o);
  const GearTable table = pt.gearTable();
  if (o.points < 3 || o.points > 100) throw InputError("command line", 0, "--points", "expected 3..100 front points");
  const auto cases = shiftCases(pt, table, o);
  std::vector<std::pair<std::string, ShiftFront>> rows;
  bool complete = true;
  const InterruptScope interrupts;  // Ctrl-C stops cleanly: finished fronts stay written
  std::size_t done = 0;
  for (const ShiftCase& c : cases) {
    const ShiftProblem problem = shiftProblem(pt, c, o);
    const bool pressure = aboutRequest(pt, [&] {
      const bool under_pressure = controlFor(problem, request.control) == ShiftControl::Pressure;
      if (under_pressure) pressureSolveOptions(request.options);  // its refusals before the line that announces the front
      return under_pressure;
    });
    std::printf("%s %s (%s) at %g km/h%s%s%s: trade-off front of %d points\n", pt.name.c_str(), problem.label().c_str(),
                typeText(problem).c_str(), c.speed_kmh, gradeText(c.grade_percent).c_str(), pedalText(c.pedal).c_str(),
                pressure ? " under pressure control" : "", o.points);
    std::fflush(stdout);
    ShiftFront front = aboutRequest(pt, [&] { return solveFront(problem, o.points, request); });
    if (interruptRequested())
      return reportInterrupted("during the front of " + problem.label() + "; " + std::to_string(done) + " of " +
                               std::to_string(cases.size()) + " fronts written under " + o.out + ", this one not");
    ++done;
    writeShiftFront(caseDirectory(o, c, cases.size()), front, !o.no_plots);
    complete = complete && front.allConverged();
    if (front.control == ShiftControl::Torque) rows.emplace_back(c.label, std::move(front));
  }
  printPaperTable(rows);
  return complete ? kExitOk : kExitNotConverged;
}

}  // namespace

void registerPareto(CLI::App& app, Action& action) {
  auto o = std::make_shared<ShiftCommandOptions>();
  CLI::App* command = app.add_subcommand("pareto", "Time/jerk trade-off front of a shift (paper section 3)");
  addShiftCommandOptions(command, *o);
  command->add_option("--points", o->points, "front points including min T and the end (default 8)");
  command->callback([o, &action] { action = [o] { return runPareto(*o); }; });
}

}  // namespace atshift::cli
