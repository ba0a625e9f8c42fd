#include "atshift/maps/map_chain_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>

#include "atshift/core/interrupt.hpp"
#include "atshift/optimization/continuation_start.hpp"
#include "atshift/powertrain/operating_point.hpp"

namespace atshift {

const char* toString(MapStart start) {
  switch (start) {
    case MapStart::Cold: return "cold";
    case MapStart::Warm: return "warm";
    case MapStart::ColdAfterWarm: return "cold_after_warm";
    case MapStart::None: return "-";
  }
  return "?";
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MapCellResult cellOf(const ShiftProblem& problem, const ShiftSolution& s, MapObjective objective, MapStart start,
                     const std::string& definition) {
  MapCellResult r;
  r.speed_kmh = problem.speedKmh();
  r.objective = toString(objective);
  r.type = problem.typeName();
  r.status = s.statusName();
  r.start = start;
  // An end of the front that was not found carries the definition as its message too.
  r.message = s.message.empty() || s.message == definition ? definition
              : definition.empty()                         ? s.message
                                                           : definition + "; " + s.message;
  if (!s.replay_message.empty()) r.message += (r.message.empty() ? "" : "; ") + ("replay: " + s.replay_message);
  r.duration = s.shiftDuration();
  r.sync_time = s.sync_time;
  r.jerk_integral = s.jerk_integral;
  r.negative_dissipation_fraction = s.worstNegativeDissipationFraction();
  r.replay_node_error = s.replay_state_error;
  const PowertrainDynamics& m = problem.model();
  const std::size_t elements = problem.powertrain().gearbox().elements.size();
  r.energy.assign(elements, kNaN);
  r.peak_reaction.assign(elements, kNaN);
  for (std::size_t k = 0; k < s.dissipated_energy.size() && k < m.slipping().size(); ++k)
    r.energy[m.slipping()[k]] = s.dissipated_energy[k];
  for (std::size_t l = 0; l < s.peak_reaction.size() && l < m.locked().size(); ++l)
    r.peak_reaction[m.locked()[l]] = s.peak_reaction[l];
  r.peak_shaft_torque = s.loads.shaft_torque.value;
  r.peak_shaft_torque_time = s.loads.shaft_torque.time;
  r.shaft_torque_min = s.loads.shaft_torque_min;
  r.output_speed_drop = s.loads.output_speed_drop;
  r.peak_element_torque.assign(elements, kNaN);
  for (std::size_t e = 0; e < s.loads.element_torque.size() && e < elements; ++e)
    r.peak_element_torque[e] = s.loads.element_torque[e].value;
  r.peak_tooth_force.assign(problem.powertrain().gearbox().gearsets.size(), kNaN);
  for (std::size_t j = 0; j < s.loads.tooth_force.size() && j < r.peak_tooth_force.size(); ++j)
    r.peak_tooth_force[j] = s.loads.tooth_force[j].value;
  r.iterations = s.total_iterations;
  r.attempts = s.attempts;
  r.stages = s.in_two_stages ? 2 : 1;
  r.finite = s.outputsFinite();
  r.wall_time = s.total_solve_time;
  r.cpu_time = s.total_cpu_time;
  return r;
}

MapCellResult withoutSolve(const Powertrain& pt, double speed, const std::string& objective, const Shift& shift,
                           const std::string& status, const std::string& message) {
  MapCellResult r;
  r.speed_kmh = speed;
  r.objective = objective;
  r.type = std::string("no end points: ") + (shift.upshift() ? "upshift" : "downshift");
  r.status = status;
  r.message = message;
  r.duration = r.sync_time = r.jerk_integral = r.negative_dissipation_fraction = r.replay_node_error = kNaN;
  r.energy.assign(pt.gearbox().elements.size(), kNaN);
  r.peak_reaction = r.peak_element_torque = r.energy;
  r.peak_tooth_force.assign(pt.gearbox().gearsets.size(), kNaN);
  r.peak_shaft_torque = r.peak_shaft_torque_time = r.shaft_torque_min = r.output_speed_drop = kNaN;
  return r;
}

}  // namespace

MapChainResult solveMapChain(const Powertrain& pt, const MapChain& chain, const std::vector<MapObjective>& objectives,
                             const MapSolveOptions& options, const MapCellDone& cell_done) {
  MapChainResult result;
  result.chain = chain.index;
  if (chain.speeds.empty()) {
    result.cells.push_back(withoutSolve(pt, kNaN, "-", chain.shift, "no_operating_point",
                                        "no vehicle speed has end points in both gears"));
    if (cell_done) cell_done(result);
    return result;
  }
  // The last converged min T of the chain and its problem: the next cell's start.
  std::optional<ShiftProblem> previous_problem;
  ShiftSolution previous;
  // Whether the last end of the front found lay at a jerk floor: the next cell's end search then
  // starts with the floor (ShiftOptimizer::endOfFront, FrontEndFirst). Floors come in ranges of
  // speed (docs/model.md §15), and the chain's order decides this, not the schedule.
  bool previous_end_at_floor = false;
  // From the highest speed down: a crawl, with the converter near stall, is the hardest cell
  // of a chain (from nothing, hundreds of iterations where the others take tens), and from its
  // neighbour it converges like the others.
  for (auto it = chain.speeds.rbegin(); it != chain.speeds.rend(); ++it) {
    const double v = *it;
    std::optional<ShiftProblem> problem;
    try {
      problem.emplace(pt, chain.shift, v, chain.grade_percent, chain.pedal);
    } catch (const NoSteadyOperatingPoint& e) {
      for (MapObjective objective : objectives)
        result.cells.push_back(withoutSolve(pt, v, toString(objective), chain.shift, "no_operating_point", e.what()));
      if (cell_done) cell_done(result);
      continue;
    } catch (const LoadLimitBelowEnd& e) {
      // A load limit the cell's own start or end point exceeds: no shift of that cell meets it.
      for (MapObjective objective : objectives)
        result.cells.push_back(withoutSolve(pt, v, toString(objective), chain.shift, "load_limit_below_end", e.what()));
      if (cell_done) cell_done(result);
      continue;
    }
    ShiftOptimizer optimizer(*problem, options.shift);
    ShiftSolution min_time;
    MapStart start = MapStart::Cold;
    if (options.continuation && previous_problem) {
      ShiftSolution guess = continuationStart(*previous_problem, previous, *problem);
      min_time = optimizer.minTimeFrom(guess, options.warm_max_iterations);
      start = MapStart::Warm;
      if (!min_time.converged() && min_time.solver.status != ocp::SolveStatus::Interrupted) {
        const int spent_iterations = min_time.total_iterations;
        const double spent_wall = min_time.total_solve_time, spent_cpu = min_time.total_cpu_time;
        min_time = optimizer.minTime();
        min_time.total_iterations += spent_iterations;
        min_time.total_solve_time += spent_wall;
        min_time.total_cpu_time += spent_cpu;
        min_time.attempts += 1;
        start = MapStart::ColdAfterWarm;
      }
    } else {
      min_time = optimizer.minTime();
    }
    if (min_time.solver.status == ocp::SolveStatus::Interrupted || interruptRequested()) {
      result.interrupted = true;
      return result;
    }
    for (MapObjective objective : objectives) {
      if (objective == MapObjective::MinTime) {
        result.cells.push_back(cellOf(*problem, min_time, objective, start, ""));
        continue;
      }
      if (!min_time.converged()) {
        // No end of the front without min T: the row says why, and counts no solve of its own
        // (min T's row has them).
        MapCellResult r = cellOf(*problem, min_time, objective, MapStart::None, "no min T to start the front from");
        r.iterations = r.attempts = 0;
        r.wall_time = r.cpu_time = 0.0;
        result.cells.push_back(r);
        continue;
      }
      std::string definition;
      const FrontEndFirst first =
          options.continuation && previous_end_at_floor ? FrontEndFirst::AtFloor : FrontEndFirst::AtTolerance;
      const ShiftSolution end = optimizer.endOfFront(min_time, &definition, {}, first);
      if (end.solver.status == ocp::SolveStatus::Interrupted || interruptRequested()) {
        result.interrupted = true;
        return result;
      }
      if (end.converged()) previous_end_at_floor = end.at_jerk_floor;
      result.cells.push_back(cellOf(*problem, end, objective, MapStart::None, definition));
    }
    if (min_time.converged()) {
      previous_problem = problem;
      previous = min_time;
    }
    if (cell_done) cell_done(result);
  }
  // The rows by speed ascending, each speed's objectives in the request's order.
  std::stable_sort(result.cells.begin(), result.cells.end(),
                   [](const MapCellResult& a, const MapCellResult& b) { return a.speed_kmh < b.speed_kmh; });
  return result;
}

}  // namespace atshift
