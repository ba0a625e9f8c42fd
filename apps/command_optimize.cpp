// atshift optimize POWERTRAIN [--shift 1-2 --speed-kmh 6] --objective min-time|min-jerk|zero-jerk
//                  [--duration S] [--intervals N] [--substeps M] [--actuators pressure|ideal] --out DIR
// Without --shift, the scenarios of the powertrain file are run, each in DIR/<shift>-<speed>kmh/.
// A shift whose elements have actuators runs under pressure control (min-time or min-jerk),
// unless --actuators ideal asks for torque control.
// Exit status 3 when any solve did not converge (its status is in summary.json).
#include <cstdio>
#include <memory>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/solve_shift.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"
#include "shift_command_options.hpp"

namespace atshift::cli {
namespace {

/// The line `optimize` prints for a shift solved under pressure control (docs/model.md §19).
void printPressureControlled(const Powertrain& pt, const ShiftCase& c, const ShiftResult& r) {
  const ShiftResult::Timing& t = r.timing;
  std::printf("%s %s (%s) at %g km/h%s%s under pressure control: %s %s, duration %.5f s (fill %.3f s, breakaway "
              "%.5f s, sync %.5f s; torque-controlled min T %.5f s), jerk integral %.4g, %d iterations, %.3f s (%d attempt%s); replay: lock "
              "at %.5f s, node error %.1e%s%s\n",
              pt.name.c_str(), r.problem->label().c_str(), typeText(*r.problem).c_str(), c.speed_kmh, gradeText(c.grade_percent).c_str(),
              pedalText(c.pedal).c_str(), toString(r.objective),
              !r.converged() ? "NOT converged" : r.optimal() ? "optimal" : "converged, END DOES NOT HOLD", t.duration, t.fill,
              t.breakaway, t.sync, t.torque_controlled_min_time, r.metrics.jerk_integral, r.statistics.total_iterations,
              r.statistics.total_wall_time, r.statistics.attempts, r.statistics.attempts == 1 ? "" : "s", r.replay.lock,
              r.replay.node_state_error, r.message.empty() ? "" : "; ", r.message.c_str());
}

/// The lines `optimize` prints for a shift solved under torque control: the problem that produced
/// the result, which for zero-jerk can be a min-jerk solve (the end of the front by its tolerance
/// definition).
void printTorqueControlled(const Powertrain& pt, const ShiftCase& c, const ShiftResult& r) {
  std::printf("%s %s (%s) at %g km/h%s%s: %s %s, duration %.5f s (sync %.5f s), jerk integral %.4g, %d iterations, %.3f s (%d attempt%s)%s%s\n",
              pt.name.c_str(), r.problem->label().c_str(), typeText(*r.problem).c_str(), c.speed_kmh,
              gradeText(c.grade_percent).c_str(), pedalText(c.pedal).c_str(), toString(r.objective), r.statusName().c_str(),
              r.timing.duration, r.timing.sync, r.metrics.jerk_integral, r.statistics.total_iterations,
              r.statistics.total_wall_time, r.statistics.attempts, r.statistics.attempts == 1 ? "" : "s",
              r.end_definition.empty() ? "" : "; asked for zero-jerk, end of the front: ", r.end_definition.c_str());
  if (r.status == ShiftStatus::NotRepresentable || r.timing.in_two_stages || r.timing.inStages())
    std::printf("  %s\n", r.message.c_str());
  if (r.continued_from_kmh)
    std::printf("  min T did not converge from nothing; found from %g km/h by continuation (summary.json's message)\n",
                *r.continued_from_kmh);
}

int runOptimize(const ShiftCommandOptions& o) {
  const ShiftRequest request = shiftRequest(o);  // the command line first, then the files
  const Powertrain pt = loadShiftPowertrain(o);
  const GearTable table = pt.gearTable();
  const auto cases = shiftCases(pt, table, o);
  const InterruptScope interrupts;  // Ctrl-C stops cleanly: finished shifts stay written
  bool all_optimal = true;
  std::size_t done = 0;
  for (const ShiftCase& c : cases) {
    const ShiftResult r = aboutRequest(pt, [&] { return solveShift(shiftProblem(pt, c, o), request); });
    if (interruptRequested())
      return reportInterrupted("during " + r.problem->label() + "; " + std::to_string(done) + " of " +
                               std::to_string(cases.size()) + " shifts written under " + o.out + ", this one not");
    writeShiftResult(caseDirectory(o, c, cases.size()), r, !o.no_plots);
    ++done;
    if (r.control == ShiftControl::Pressure) printPressureControlled(pt, c, r);
    else printTorqueControlled(pt, c, r);
    // Under pressure control an end that does not hold is no optimum of the shift (exit status 3).
    all_optimal = all_optimal && r.optimal();
  }
  return all_optimal ? kExitOk : kExitNotConverged;
}

}  // namespace

void registerOptimize(CLI::App& app, Action& action) {
  auto o = std::make_shared<ShiftCommandOptions>();
  CLI::App* command = app.add_subcommand("optimize", "Optimal shift transient: min-time, min-jerk or zero-jerk");
  addShiftCommandOptions(command, *o);
  command->add_option("--objective", o->objective, "min-time (default), min-jerk or zero-jerk");
  command->add_option("--duration", o->duration, "shift duration for min-jerk [s]");
  command->callback([o, &action] { action = [o] { return runOptimize(*o); }; });
}

}  // namespace atshift::cli
