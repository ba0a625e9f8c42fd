#include "atshift/maps/map_chain_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "atshift/core/format_number.hpp"
#include "atshift/core/interrupt.hpp"
#include "atshift/optimization/continuation_ladder.hpp"
#include "atshift/optimization/continuation_start.hpp"
#include "atshift/powertrain/operating_point.hpp"

namespace atshift {

const char* toString(MapStart start) {
  switch (start) {
    case MapStart::Cold: return "cold";
    case MapStart::Warm: return "warm";
    case MapStart::ColdAfterWarm: return "cold_after_warm";
    case MapStart::WarmRetry: return "warm_retry";
    case MapStart::None: return "-";
  }
  return "?";
}

std::optional<MapStart> parseMapStart(const std::string& text) {
  for (MapStart s : {MapStart::Cold, MapStart::Warm, MapStart::ColdAfterWarm, MapStart::WarmRetry, MapStart::None})
    if (text == toString(s)) return s;
  return std::nullopt;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

MapCellResult cellOf(const ShiftProblem& problem, const ShiftSolution& s, MapObjective objective, MapStart start,
                     const std::string& definition) {
  MapCellResult r;
  r.speed_kmh = problem.speedKmh();
  r.objective = objective;
  r.type = mapCellType(problem.type());
  r.status = mapCellStatus(s.solver.status, s.not_representable);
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
  r.stages = s.in_two_stages || s.stages.active() ? 2 : 1;
  r.finite = s.outputsFinite();
  r.wall_time = s.total_solve_time;
  r.cpu_time = s.total_cpu_time;
  return r;
}

MapCellResult withoutSolve(const Powertrain& pt, double speed, std::optional<MapObjective> objective, const Shift& shift,
                           MapCellStatus status, const std::string& message) {
  MapCellResult r;
  r.speed_kmh = speed;
  r.objective = objective;
  r.type = mapCellTypeWithoutEndPoints(shift.upshift());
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

std::vector<std::size_t> mapRetrySources(const std::vector<double>& speeds, const std::vector<bool>& converged,
                                         std::size_t cell) {
  std::vector<std::size_t> sources;
  for (std::size_t i = 0; i < speeds.size(); ++i)
    if (i != cell && converged[i]) sources.push_back(i);
  // Nearest first; at equal distance the faster (the chain's direction), then by index, so the
  // order is total.
  std::sort(sources.begin(), sources.end(), [&](std::size_t a, std::size_t b) {
    const double da = std::abs(speeds[a] - speeds[cell]), db = std::abs(speeds[b] - speeds[cell]);
    if (da != db) return da < db;
    return speeds[a] != speeds[b] ? speeds[a] > speeds[b] : a > b;
  });
  return sources;
}

std::vector<std::size_t> mapRetryCells(const std::vector<double>& speeds, const std::vector<bool>& converged,
                                       const std::vector<bool>& retry) {
  std::vector<std::pair<double, std::size_t>> cells;  // (distance to the nearest converged cell, cell)
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    if (!retry[i] || converged[i]) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < speeds.size(); ++j)
      if (converged[j]) nearest = std::min(nearest, std::abs(speeds[j] - speeds[i]));
    if (std::isfinite(nearest)) cells.emplace_back(nearest, i);
  }
  std::sort(cells.begin(), cells.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    return speeds[a.second] != speeds[b.second] ? speeds[a.second] > speeds[b.second] : a.second > b.second;
  });
  std::vector<std::size_t> order;
  for (const auto& c : cells) order.push_back(c.second);
  return order;
}

namespace {

/// One chain's solve (solveMapChain): its cells by speed ascending, the first pass from the
/// highest speed down, and the retries.
class ChainSolve {
 public:
  ChainSolve(const Powertrain& pt, const MapChain& chain, const std::vector<MapObjective>& objectives,
             const MapSolveOptions& options, const MapCellDone& cell_done)
      : pt(pt), chain(chain), objectives(objectives), options(options), cell_done(cell_done), cells(chain.speeds.size()) {
    result.chain = chain.index;
  }

  MapChainResult run() {
    if (chain.speeds.empty()) {
      result.cells.push_back(withoutSolve(pt, kNaN, std::nullopt, chain.shift, MapCellStatus::NoOperatingPoint,
                                          "no vehicle speed has end points in both gears"));
      if (cell_done) cell_done(result);
      return result;
    }
    if (!firstPass() || (options.continuation && !retries())) {
      result.interrupted = true;
      return result;
    }
    assemble();
    return result;
  }

 private:
  // Per cell, by speed ascending (chain.speeds' order): its problem (none without end points),
  // its min T and how it started, the cell its warm start came from, whether its end of the front
  // was found and lay at a jerk floor, and its rows.
  struct Cell {
    std::optional<ShiftProblem> problem;
    ShiftSolution min_time;
    MapStart start = MapStart::None;
    std::optional<std::size_t> warm_from;
    std::optional<bool> end_at_floor;
    std::vector<MapCellResult> rows;
  };

  // The rows by speed ascending, each speed's objectives in the request's order.
  void assemble() {
    result.cells.clear();
    for (const Cell& c : cells) result.cells.insert(result.cells.end(), c.rows.begin(), c.rows.end());
  }
  void done() {
    if (!cell_done) return;
    assemble();
    cell_done(result);
  }

  // Cell i's rows from its min T: min T's, and the end of the front from it (looking first where
  // `first` says). False when interrupted.
  bool fillRows(std::size_t i, ShiftOptimizer& optimizer, FrontEndFirst first) {
    Cell& c = cells[i];
    c.rows.clear();
    for (MapObjective objective : objectives) {
      if (objective == MapObjective::MinTime) {
        c.rows.push_back(cellOf(*c.problem, c.min_time, objective, c.start, ""));
        continue;
      }
      if (!c.min_time.converged()) {
        // No end of the front without min T: the row says why, and counts no solve of its own
        // (min T's row has them).
        MapCellResult r = cellOf(*c.problem, c.min_time, objective, MapStart::None, "no min T to start the front from");
        r.iterations = r.attempts = 0;
        r.wall_time = r.cpu_time = 0.0;
        c.rows.push_back(r);
        continue;
      }
      std::string definition;
      const ShiftSolution end = optimizer.endOfFront(c.min_time, &definition, {}, first);
      if (end.solver.status == ocp::SolveStatus::Interrupted || interruptRequested()) return false;
      if (end.converged()) c.end_at_floor = end.at_jerk_floor;
      c.rows.push_back(cellOf(*c.problem, end, objective, MapStart::None, definition));
    }
    return true;
  }

  /// Cell i's problem, or its rows without a solve (false) where it has no end points.
  bool pose(std::size_t i) {
    const double v = chain.speeds[i];
    Cell& c = cells[i];
    try {
      c.problem.emplace(pt, chain.shift, v, chain.grade_percent, chain.pedal);
      return true;
    } catch (const NoSteadyOperatingPoint& e) {
      for (MapObjective objective : objectives)
        c.rows.push_back(withoutSolve(pt, v, objective, chain.shift, MapCellStatus::NoOperatingPoint, e.what()));
    } catch (const LoadLimitBelowEnd& e) {
      // A load limit the cell's own start or end point exceeds: no shift of that cell meets it.
      for (MapObjective objective : objectives)
        c.rows.push_back(withoutSolve(pt, v, objective, chain.shift, MapCellStatus::LoadLimitBelowEnd, e.what()));
    }
    return false;
  }

  /// Cell i's min T: from the last converged cell where there is one (continuation), and from
  /// nothing where that fails.
  void solveMinTime(std::size_t i, ShiftOptimizer& optimizer) {
    Cell& c = cells[i];
    c.start = MapStart::Cold;
    if (!(options.continuation && previous)) {
      c.min_time = optimizer.minTime();
      return;
    }
    const Cell& from = cells[*previous];
    const ShiftSolution guess = continuationStart(*from.problem, from.min_time, *c.problem);
    c.min_time = optimizer.minTimeFrom(guess, options.warm_max_iterations);
    c.start = MapStart::Warm;
    c.warm_from = previous;
    if (!c.min_time.converged() && c.min_time.solver.status != ocp::SolveStatus::Interrupted) {
      const int spent_iterations = c.min_time.total_iterations;
      const double spent_wall = c.min_time.total_solve_time, spent_cpu = c.min_time.total_cpu_time;
      c.min_time = optimizer.minTime();
      c.min_time.total_iterations += spent_iterations;
      c.min_time.total_solve_time += spent_wall;
      c.min_time.total_cpu_time += spent_cpu;
      c.min_time.attempts += 1;
      c.start = MapStart::ColdAfterWarm;
    }
  }

  /// From the highest speed down: a crawl, with the converter near stall, is the hardest cell of
  /// a chain (from nothing, hundreds of iterations where the others take tens), and from its
  /// neighbour it converges like the others. False when interrupted.
  bool firstPass() {
    for (std::size_t i = cells.size(); i-- > 0;) {
      if (!pose(i)) {
        done();
        continue;
      }
      Cell& c = cells[i];
      ShiftOptimizer optimizer(*c.problem, options.shift);
      solveMinTime(i, optimizer);
      if (c.min_time.solver.status == ocp::SolveStatus::Interrupted || interruptRequested()) return false;
      const FrontEndFirst first =
          options.continuation && previous_end_at_floor ? FrontEndFirst::AtFloor : FrontEndFirst::AtTolerance;
      if (!fillRows(i, optimizer, first)) return false;
      if (c.end_at_floor) previous_end_at_floor = *c.end_at_floor;
      if (c.min_time.converged()) previous = i;
      done();
    }
    return true;
  }

  /// The retries: each failed cell from the chain's converged cells (see the header). False when
  /// interrupted.
  bool retries() {
    const std::size_t n = cells.size();
    std::vector<bool> converged(n), retry(n);
    for (std::size_t i = 0; i < n; ++i) {
      converged[i] = cells[i].problem && cells[i].min_time.converged();
      retry[i] = cells[i].problem && worthAContinuation(cells[i].min_time);
    }
    for (std::size_t i : mapRetryCells(chain.speeds, converged, retry)) {
      if (!retryCell(i, converged)) return false;
      done();
    }
    return true;
  }

  /// Cell i's retries from the converged cells, nearest first, within their own budget.
  bool retryCell(std::size_t i, std::vector<bool>& converged) {
    Cell& c = cells[i];
    ShiftSolution& failed = c.min_time;
    std::string tried;  // the speeds of the retries that did not converge
    double retries_cpu = 0.0;
    bool out_of_budget = false;
    for (std::size_t j : mapRetrySources(chain.speeds, converged, i)) {
      if (c.warm_from && *c.warm_from == j) continue;  // the warm start's own: the same solve again
      // The retries of a cell have a budget of their own, as the cold retry after a warm start does.
      if (options.shift.time_budget > 0.0 && retries_cpu >= options.shift.time_budget) {
        out_of_budget = true;
        break;
      }
      const Cell& from = cells[j];
      ShiftOptimizer optimizer(*c.problem, options.shift);
      ShiftSolution again =
          optimizer.minTimeFrom(continuationStart(*from.problem, from.min_time, *c.problem), options.warm_max_iterations);
      if (again.solver.status == ocp::SolveStatus::Interrupted || interruptRequested()) return false;
      retries_cpu += again.total_cpu_time;
      if (!again.converged()) {
        tried += (tried.empty() ? "" : ", ") + formatNumber(chain.speeds[j]);
        failed.addCostOf(again);
        continue;
      }
      again.addCostOf(failed);
      again.message = "from the converged cell at " + formatNumber(chain.speeds[j]) + " km/h, retried after min T " +
                      (c.start == MapStart::Cold ? "from nothing" : "warm and from nothing") + " ended " +
                      failed.statusName() + (tried.empty() ? "" : " (the retries from " + tried + " km/h did not converge)") +
                      (again.message.empty() ? "" : "; " + again.message);
      c.min_time = std::move(again);
      c.start = MapStart::WarmRetry;
      converged[i] = true;
      const FrontEndFirst first = from.end_at_floor.value_or(false) ? FrontEndFirst::AtFloor : FrontEndFirst::AtTolerance;
      return fillRows(i, optimizer, first);
    }
    if (c.start != MapStart::WarmRetry && (!tried.empty() || out_of_budget)) {
      failed.message += (failed.message.empty() ? "" : "; ") +
                        (tried.empty() ? std::string("not retried") : "retried from the converged cells at " + tried + " km/h") +
                        (out_of_budget ? ", then the retries' time budget ran out" : ": none converged");
      ShiftOptimizer unused(*c.problem, options.shift);  // no end of the front without min T: no solve
      fillRows(i, unused, FrontEndFirst::AtTolerance);
    }
    return true;
  }

  const Powertrain& pt;
  const MapChain& chain;
  const std::vector<MapObjective>& objectives;
  const MapSolveOptions& options;
  const MapCellDone& cell_done;
  MapChainResult result;
  std::vector<Cell> cells;
  // The last converged min T of the chain: the next cell's start.
  std::optional<std::size_t> previous;
  // Whether the last end of the front found lay at a jerk floor: the next cell's end search then
  // starts with the floor (ShiftOptimizer::endOfFront, FrontEndFirst). Floors come in ranges of
  // speed (docs/model.md §16), and the chain's order decides this, not the schedule.
  bool previous_end_at_floor = false;
};

}  // namespace

MapChainResult solveMapChain(const Powertrain& pt, const MapChain& chain, const std::vector<MapObjective>& objectives,
                             const MapSolveOptions& options, const MapCellDone& cell_done) {
  return ChainSolve(pt, chain, objectives, options, cell_done).run();
}

}  // namespace atshift
