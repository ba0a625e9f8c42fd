// atshift sweep POWERTRAIN [--shifts up|down|skip|all|1-2,4-5] [--pedal road,0,0.5,1] [--speeds K]
//              [--objectives min-time,zero-jerk] [--intervals N] --out DIR
// The robustness sweep: every shift of the kinds asked for (default: the adjacent upshifts), for
// each driver demand (road load, or a pedal position), at K vehicle speeds spread over the range
// where both gears have their end points (steady, or quasi-steady under the pedal), for each
// objective. Every run ends with a status (optimal, not representable, infeasible, iteration
// limit, no operating point, ...) and nothing non-finite in its outputs; DIR/sweep.csv has one
// row per run and DIR/summary.json the table solved / not representable / infeasible / failed
// per shift and per shift type. Exit 0 when the sweep completed (whatever the statuses), 3 when
// any output was non-finite (a bug: the table says where).
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <memory>
#include <sstream>
#include <string>

#include "atshift/core/domain_error.hpp"
#include "atshift/core/input_error.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/io/atomic_file.hpp"
#include "atshift/powertrain/operating_point.hpp"
#include "atshift/io/json_writer.hpp"
#include "atshift/maps/reachable_speed_range.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/formats/powertrain_loader.hpp"
#include "atshift/optimization/shift_optimizer.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "commands.hpp"
#include "grid_arguments.hpp"
#include "shift_arguments.hpp"

namespace atshift::cli {
namespace {

struct Options {
  std::string powertrain, shifts = "up", objectives = "min-time,zero-jerk", out, end = "steady", pedals = "road";
  int speeds = 5, intervals = 50, max_iterations = 3000;
  double time_budget = 120.0;
};

struct Row {
  std::string shift, type, demand, objective, status, message;
  double speed = 0.0, duration = NAN, jerk = NAN, sync = NAN;
  /// The replayed controls' worst element: −∫min(0, −tau·slip) over its dissipated energy.
  double negative_fraction = NAN, replay_error = NAN, solve_time = NAN, cpu_time = NAN;
  int iterations = 0;  ///< over every solve the result took (ShiftSolution::total_iterations)
  bool finite = true;
  int stages = 1;  ///< 2: the steady end reached in two stages (ShiftSolution::in_two_stages)
};

int run(const Options& o) {
  if (o.speeds < 1 || o.speeds > 50) throw InputError("command line", 0, "--speeds", "expected 1..50 speeds per shift");
  if (o.intervals < 2 || o.intervals > 5000) throw InputError("command line", 0, "--intervals", "expected 2..5000");
  if (o.max_iterations < 1) throw InputError("command line", 0, "--max-iterations", "expected a positive count");
  if (!(std::isfinite(o.time_budget) && o.time_budget >= 0.0))
    throw InputError("command line", 0, "--time-budget", "expected seconds >= 0 (0: none)");
  const std::vector<std::string> objectives = splitList(o.objectives);
  for (const std::string& name : objectives)
    if (name != "min-time" && name != "zero-jerk")
      throw InputError("command line", 0, "--objectives", "expected min-time and/or zero-jerk, got '" + name + "'");
  if (objectives.empty()) throw InputError("command line", 0, "--objectives", "expected at least one objective");
  if (o.end != "steady" && o.end != "sync")
    throw InputError("command line", 0, "--end", "expected steady or sync, got '" + o.end + "'");
  const Powertrain pt = loadPowertrain(o.powertrain);
  const GearTable table = pt.gearTable();
  const std::vector<const Shift*> shifts = selectShifts(pt, table, o.shifts);
  const std::vector<std::optional<double>> pedals = parsePedals(o.pedals);
  if (::mkdir(o.out.c_str(), 0755) != 0 && errno != EEXIST)
    throw InputError("command line", 0, "--out", "cannot create directory '" + o.out + "'");
  const InterruptScope interrupts;
  ShiftSolveOptions options;
  options.intervals = o.intervals;
  options.ipopt.max_iterations = o.max_iterations;
  options.time_budget = o.time_budget;
  options.end = o.end == "sync" ? ShiftEnd::Sync : ShiftEnd::Steady;
  options.ipopt.stop_requested = [] { return interruptRequested(); };
  std::vector<Row> rows;
  for (const Shift* shift : shifts)
    for (const std::optional<double>& pedal : pedals) {
    const std::string label = pt.gearbox().gears[shift->from].name + "-" + pt.gearbox().gears[shift->to].name;
    const std::string demand = demandLabel(pedal);
    // A run whose problem could not be built (no end point) has no power-on/off type: it is
    // tallied under the direction alone, marked as such.
    const std::string untyped = std::string("no end points: ") + (shift->upshift() ? "upshift" : "downshift");
    const auto [lo, hi] = reachableSpeedRange(pt, *shift, pedal, 0.0);
    if (lo == 0.0) {
      rows.push_back({label, untyped, demand, "-", "no_operating_point",
                      "no vehicle speed has end points in both gears"});
      std::printf("%-5s %-5s no vehicle speed up to 150 km/h has end points in both gears\n", label.c_str(), demand.c_str());
      continue;
    }
    // One speed when the range is a single point (not the same problem K times).
    for (const double v : speedsAcross(lo, hi, o.speeds)) {
      for (const std::string& objective : objectives) {
        Row row{label, untyped, demand, objective, "", "", v};
        try {
          const ShiftProblem problem(pt, *shift, v, 0.0, pedal);
          row.type = problem.typeName();
          ShiftOptimizer optimizer(problem, options);
          ShiftSolution s = optimizer.minTime();
          std::string definition;
          if (objective == "zero-jerk" && s.converged()) s = optimizer.endOfFront(s, &definition);
          row.status = s.statusName();
          // An end of the front that was not found carries the definition as its message too.
          row.message = s.message.empty() || s.message == definition ? definition
                        : definition.empty()                         ? s.message
                                                                     : definition + "; " + s.message;
          row.duration = s.shiftDuration();
          row.jerk = s.jerk_integral;
          row.iterations = s.total_iterations;
          row.solve_time = s.total_solve_time;
          row.cpu_time = s.total_cpu_time;
          row.sync = s.sync_time;
          row.stages = s.in_two_stages ? 2 : 1;
          row.negative_fraction = s.worstNegativeDissipationFraction();
          row.replay_error = s.replay_state_error;
          if (!s.replay_message.empty()) row.message += (row.message.empty() ? "" : "; ") + ("replay: " + s.replay_message);
          row.finite = s.outputsFinite();
        } catch (const NoSteadyOperatingPoint& e) {
          row.status = "no_operating_point";
          row.message = e.what();
        } catch (const DomainError& e) {  // a shift the model cannot make at any speed
          throw InputError(pt.source_file, 0, e.item(), e.detail());
        }
        if (interruptRequested())
          return reportInterrupted("during " + label + " at " + numberText(v) + " km/h; nothing written to " + o.out);
        std::printf("%-5s %-5s %7.2f km/h %-9s %-18s T = %.5f s  sync %.5f s  A = %.4g  %d iterations %.2f s (CPU %.2f s)  motoring %.1e%s%s\n",
                    label.c_str(), demand.c_str(), v, objective.c_str(), row.status.c_str(), row.duration, row.sync,
                    row.jerk, row.iterations, row.solve_time, row.cpu_time, row.negative_fraction,
                    row.stages == 2 ? "  in two stages" : "", row.finite ? "" : "  NON-FINITE OUTPUT");
        std::fflush(stdout);
        rows.push_back(row);
      }
    }
  }
  // Per shift and per type: solved (optimal or acceptable), not representable (the optimum
  // needs a slip to change sign), infeasible (Ipopt's local infeasibility or no operating
  // point), failed (iteration limit, numerical failure, ...).
  struct Tally { int solved = 0, not_representable = 0, infeasible = 0, failed = 0; };
  std::map<std::string, Tally> tally, by_type;
  std::vector<std::string> order, type_order;
  bool finite = true;
  double worst_negative = 0.0;  // over the solved runs
  auto count = [](Tally& t, const std::string& status) {
    if (status == "optimal" || status == "acceptable") ++t.solved;
    else if (status == "not_representable") ++t.not_representable;
    else if (status == "infeasible" || status == "no_operating_point") ++t.infeasible;
    else ++t.failed;
  };
  for (const Row& r : rows) {
    if ((r.status == "optimal" || r.status == "acceptable") && std::isfinite(r.negative_fraction))
      worst_negative = std::max(worst_negative, r.negative_fraction);
    const std::string key = r.shift + (r.demand == "road" ? "" : " pedal " + r.demand);
    if (!tally.count(key)) order.push_back(key);
    if (!by_type.count(r.type)) type_order.push_back(r.type);
    count(tally[key], r.status);
    count(by_type[r.type], r.status);
    finite = finite && r.finite;
  }
  writeFileAtomically(o.out + "/sweep.csv", [&](std::ostream& out) {
    out << "shift,type,pedal,speed_kmh,objective,status,duration_s,jerk_integral,iterations,finite,sync_time_s,"
           "negative_dissipation_fraction,replay_node_error,solve_time_s,cpu_time_s,stages,message\n";
    for (const Row& r : rows)
      out << r.shift << ',' << r.type << ',' << r.demand << ',' << JsonWriter::number(r.speed) << ',' << r.objective << ','
          << r.status << ',' << JsonWriter::number(r.duration) << ',' << JsonWriter::number(r.jerk) << ',' << r.iterations
          << ',' << (r.finite ? "yes" : "no") << ',' << JsonWriter::number(r.sync) << ','
          << JsonWriter::number(r.negative_fraction) << ',' << JsonWriter::number(r.replay_error) << ','
          << JsonWriter::number(r.solve_time) << ',' << JsonWriter::number(r.cpu_time) << ',' << r.stages << ',' << JsonWriter::escape(r.message)
          << '\n';
  });
  auto writeTally = [](JsonWriter& json, const Tally& t) {
    json.key("solved").value(t.solved).key("not_representable").value(t.not_representable)
        .key("infeasible").value(t.infeasible).key("failed").value(t.failed);
  };
  writeFileAtomically(o.out + "/summary.json", [&](std::ostream& out) {
    JsonWriter json(out);
    json.beginObject().key("powertrain").value(pt.name).key("runs").value(static_cast<int>(rows.size()));
    json.key("all_outputs_finite").value(finite);
    json.key("worst_negative_dissipation_fraction").value(worst_negative);
    json.key("shifts").beginArray();
    for (const std::string& s : order) {
      json.beginObject().key("shift").value(s);
      writeTally(json, tally[s]);
      json.endObject();
    }
    json.endArray().key("types").beginArray();
    for (const std::string& s : type_order) {
      json.beginObject().key("type").value(s);
      writeTally(json, by_type[s]);
      json.endObject();
    }
    json.endArray().endObject();
  });
  std::printf("\nworst negative dissipation of a replayed solution: %.2e of the element's dissipated energy\n",
              worst_negative);
  auto printTable = [](const char* what, const std::vector<std::string>& keys, std::map<std::string, Tally>& t) {
    std::printf("\n| %s | solved | not representable | infeasible | failed |\n|---|---:|---:|---:|---:|\n", what);
    for (const std::string& s : keys)
      std::printf("| %s | %d | %d | %d | %d |\n", s.c_str(), t[s].solved, t[s].not_representable, t[s].infeasible, t[s].failed);
  };
  printTable("shift", order, tally);
  printTable("type", type_order, by_type);
  return finite ? kExitOk : kExitNotConverged;
}

}  // namespace

void registerSweep(CLI::App& app, Action& action) {
  auto o = std::make_shared<Options>();
  CLI::App* command = app.add_subcommand("sweep", "Robustness sweep: every shift asked for at several speeds and demands, min-time and zero-jerk");
  command->add_option("POWERTRAIN", o->powertrain, "powertrain file (atshift-powertrain/1)")->required();
  command->add_option("--shifts", o->shifts, kShiftsHelp);
  command->add_option("--pedal", o->pedals, kPedalHelp);
  command->add_option("--speeds", o->speeds, "vehicle speeds per shift across its reachable range (default 5)");
  command->add_option("--objectives", o->objectives, "min-time and/or zero-jerk, comma separated (default both)");
  command->add_option("--intervals", o->intervals, "multiple-shooting intervals N (default 50)");
  command->add_option("--max-iterations", o->max_iterations,
                      "Ipopt iteration limit of each solve (default 3000; min T's ladder makes up to eight)");
  command->add_option("--time-budget", o->time_budget,
                      "solver CPU seconds per run, all its attempts together, on the solving thread's clock "
                      "(waiting for the processor does not count; default 120; 0: none): a run that spends it is "
                      "reported time_limit, a failure");
  command->add_option("--end", o->end, "steady (default) or sync: where each shift ends (see optimize --end)");
  command->add_option("--out", o->out, "output directory")->required();
  command->callback([o, &action] { action = [o] { return run(*o); }; });
}

}  // namespace atshift::cli
