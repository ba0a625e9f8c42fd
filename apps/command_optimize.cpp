// atshift optimize POWERTRAIN [--shift 1-2 --speed-kmh 6] --objective min-time|min-jerk|zero-jerk
//                  [--duration S] [--intervals N] [--substeps M] [--actuators pressure|ideal] --out DIR
// Without --shift, the scenarios of the powertrain file are run, each in DIR/<shift>-<speed>kmh/.
// A shift whose elements have actuators runs under pressure control (min-time or min-jerk),
// unless --actuators ideal asks for torque control.
// Exit status 3 when any solve did not converge (its status is in summary.json).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/maps/continuation_ladder.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "commands.hpp"
#include "domain_errors.hpp"
#include "shift_arguments.hpp"
#include "shift_command_options.hpp"

namespace atshift::cli {
namespace {

/// One case under pressure control (docs/model.md §19): min T over the fill, torque and inertia
/// phases, written to its directory. Returns 0, or the exit status when Ctrl-C stopped it
/// (nothing written).
int runUnderPressureControl(const Powertrain& pt, const ShiftCase& c, const ShiftCommandOptions& o, std::size_t cases,
                             std::size_t done, bool* converged) {
  if (o.objective == "zero-jerk")
    throw InputError("command line", 0, "--objective",
                     "zero-jerk (the end of the front) is torque-controlled only: under pressure control use pareto, or "
                     "--actuators ideal");
  const ActuatedShiftSolveOptions options = actuatedSolveOptions(o);
  const ActuatedShiftProblem problem = aboutPowertrainFile(pt, [&] { return ActuatedShiftProblem(shiftProblem(pt, c, o)); });
  // A duration the problem cannot take is the user's to change: checked before any solve.
  if (o.objective == "min-jerk") {
    try {
      problem.minJerk(o.duration, options.grid, {o.duration, o.duration});  // the steps follow the duration (Reach)
    } catch (const std::invalid_argument& e) {
      throw InputError("command line", 0, "--duration", e.what());
    }
  }
  const ActuatedShiftOptimizer optimizer(problem, options);
  ActuatedShiftSolution solution = optimizer.minTime();
  // Min A starts from min T where that converged (a longer shift is min T stretched).
  if (o.objective == "min-jerk") {
    if (solution.converged()) {
      solution = optimizer.minJerk(o.duration, solution);
    } else {
      solution.objective = ShiftObjective::MinJerk;
      solution.message = "min A's start, min T, did not converge (" + solution.message + ")";
    }
  }
  const ShiftProblem& shift = problem.shiftProblem();
  if (interruptRequested()) {
    return reportInterrupted("during " + shift.label() + "; " + std::to_string(done) + " of " + std::to_string(cases) +
                             " shifts written under " + o.out + ", this one not");
  }
  writeActuatedSolution(caseDirectory(o, c, cases), problem, solution, options, !o.no_plots);
  const ActuatedReplayCheck& r = solution.replay;
  std::printf("%s %s (%s) at %g km/h%s%s under pressure control: %s %s, duration %.5f s (fill %.3f s, breakaway "
              "%.5f s, sync %.5f s; torque-controlled min T %.5f s), jerk integral %.4g, %d iterations, %.3f s (%d attempt%s); replay: lock "
              "at %.5f s, node error %.1e%s%s\n",
              pt.name.c_str(), shift.label().c_str(), typeText(shift).c_str(), c.speed_kmh, gradeText(c.grade_percent).c_str(),
              pedalText(c.pedal).c_str(), toString(solution.objective),
              !solution.converged() ? "NOT converged" : solution.endHolds() ? "optimal" : "converged, END DOES NOT HOLD",
              solution.duration,
              problem.fillTime(),
              solution.phase_start.empty() ? 0.0 : solution.phase_start[static_cast<std::size_t>(problem.inertiaPhase())],
              r.sync_time, solution.torque_controlled_duration, solution.jerk_integral, solution.total_iterations,
              solution.total_solve_time, solution.attempts, solution.attempts == 1 ? "" : "s",
              r.lock_time, r.node_state_error, solution.message.empty() ? "" : "; ", solution.message.c_str());
  *converged = solution.endHolds();  // an end that does not hold is no optimum of the shift (exit status 3)
  return 0;
}

int runOptimize(const ShiftCommandOptions& o) {
  const ShiftSolveOptions options = solveOptions(o);  // the command line first, then the files
  const Powertrain pt = loadShiftPowertrain(o);
  const GearTable table = pt.gearTable();
  if (o.objective != "min-time" && o.objective != "min-jerk" && o.objective != "zero-jerk")
    throw InputError("command line", 0, "--objective", "expected min-time, min-jerk or zero-jerk, got '" + o.objective + "'");
  if (o.objective == "min-jerk" && !(std::isfinite(o.duration) && o.duration > 0.0 && o.duration <= 10.0))
    throw InputError("command line", 0, "--duration", "min-jerk needs a shift duration in (0, 10] s");
  const auto cases = shiftCases(pt, table, o);
  const InterruptScope interrupts;  // Ctrl-C stops cleanly: finished shifts stay written
  bool all_converged = true;
  std::size_t done = 0;
  for (const ShiftCase& c : cases) {
    if (underPressureControl(pt, *c.shift, o.actuators)) {
      bool converged = false;
      if (const int stopped = runUnderPressureControl(pt, c, o, cases.size(), done, &converged)) return stopped;
      all_converged = all_converged && converged;
      ++done;
      continue;
    }
    ShiftProblem problem = shiftProblem(pt, c, o);
    ShiftOptimizer optimizer(problem, options);
    std::string definition;
    ShiftSolution solution;
    double continued_from = NAN;  // the easier cell's speed where min T was found by continuation
    withSubstepsChecked([&] {
      // min T from nothing, and where it fails as a method, by continuation from an easier cell
      // of the same shift (continuation_ladder.hpp) before its failure stands.
      if (o.objective == "min-time") {
        solution = minTimeWithContinuation(optimizer, {}, &continued_from);
      } else {
        const ShiftSolution min_time = minTimeWithContinuation(optimizer, {}, &continued_from);
        // A fixed duration is its own problem: it starts from min T where that converged, and
        // from the linear guess where it did not (min T failing says nothing of a longer shift).
        if (o.objective == "min-jerk") solution = optimizer.minJerk(o.duration, min_time.converged() ? &min_time : nullptr);
        else if (!min_time.converged()) solution = min_time;
        else
          solution = optimizer.endOfFront(min_time, &definition, [](const std::string& line) {
            std::printf("  %s\n", line.c_str());
            std::fflush(stdout);
          });
      }
    });
    if (interruptRequested())
      return reportInterrupted("during " + problem.label() + "; " + std::to_string(done) + " of " +
                               std::to_string(cases.size()) + " shifts written under " + o.out + ", this one not");
    const std::string dir = caseDirectory(o, c, cases.size());
    writeSolution(dir, "", problem, solution, options, definition, !o.no_plots);
    ++done;
    // The problem that produced the result, which for zero-jerk can be a min-jerk solve (the
    // end of the front by its tolerance definition).
    std::printf("%s %s (%s) at %g km/h%s%s: %s %s, duration %.5f s (sync %.5f s), jerk integral %.4g, %d iterations, %.3f s (%d attempt%s)%s%s\n",
                pt.name.c_str(), problem.label().c_str(), typeText(problem).c_str(), c.speed_kmh,
                gradeText(c.grade_percent).c_str(), pedalText(c.pedal).c_str(), toString(solution.objective),
                solution.statusName().c_str(), solution.shiftDuration(), solution.sync_time, solution.jerk_integral,
                solution.total_iterations, solution.total_solve_time, solution.attempts, solution.attempts == 1 ? "" : "s",
                definition.empty() ? "" : "; asked for zero-jerk, end of the front: ", definition.c_str());
    if (solution.not_representable || solution.in_two_stages || solution.stages.active()) std::printf("  %s\n", solution.message.c_str());
    if (std::isfinite(continued_from))
      std::printf("  min T did not converge from nothing; found from %g km/h by continuation (summary.json's message)\n",
                  continued_from);
    all_converged = all_converged && solution.converged();
  }
  return all_converged ? kExitOk : kExitNotConverged;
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
