#pragma once
// Solving one chain of a shift map (shift_map_grid.hpp): its cells one after another, from the
// highest speed down. The first cell's min T is solved from nothing (ShiftOptimizer::minTime's
// whole ladder); each later cell's starts from the last converged min T of the chain moved onto
// the cell's ends (continuationStart), one solve of at most warm_max_iterations
// (ShiftOptimizer::minTimeFrom); where that does not converge, min T is solved again from
// nothing, the cold retry. The end of the front (MapObjective::ZeroJerk) starts from the same
// cell's min T; where the chain's last end lay at a jerk floor, its search starts with the floor
// (FrontEndFirst::AtFloor) instead of a bounded solve the floor makes infeasible. Why downwards:
// a crawl, with the converter near stall, is a chain's hardest cell; from nothing it takes
// hundreds of iterations (the hauler's 7-8 at 1.8 km/h 742, its 6-7 at 1.6 km/h 388 and only to
// Ipopt's acceptable level), from its faster neighbour tens (96 and 53, optimal).
//
// After the pass, before a failure stands (issue 32: a verdict only where nothing else solves
// the cell), every cell whose min T did not converge and is worth it (worthAContinuation: not
// `infeasible` with evidence, not `not_representable`, not interrupted, not out of its time
// budget) is retried from each converged cell of the chain, faster and slower, nearest in speed
// first (mapRetrySources), until one converges: one solve of at most warm_max_iterations from
// that cell's min T moved onto the cell's ends, as the warm start is. The neighbour the warm start
// came from is not tried again (the same start, the same solve). The cells are retried nearest
// to a converged cell first (mapRetryCells), and a cell so solved is a start for the next ones, so
// a run of failures is marched through from its ends. A cell solved so has the start `warm_retry`;
// its end of the front follows from its min T as any cell's, looking at a jerk floor first where
// the end of the cell it was solved from lay at one. Every retry counts in the cell's iterations,
// attempts and times, the failed ones too; a cell's retries stop when they have spent its time
// budget (ShiftSolveOptions::time_budget, each retry's own limit too). Why every converged cell,
// not only the next ones: each retry is one solve of bounded cost, and without it the failure is
// the cell's word (a cell solved cold at the top of a chain has only slower neighbours).
// Nothing else enters a chain's result: it is a function of the chain and the options,
// whichever process solves it (the retries' order is fixed by the chain, not by the schedule).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "atshift/maps/map_cell_status.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/optimization/shift_optimizer.hpp"

namespace atshift {

struct MapSolveOptions {
  ShiftSolveOptions shift;
  /// Warm-start each cell's min T from its neighbour (false: every cell from nothing, the cold
  /// map that the continuation is measured against).
  bool continuation = true;
  /// The warm start's iteration limit: the continuation's solves that converge take tens of
  /// iterations (at most 96 over the reference sweep's upshifts); one that has not converged by
  /// then is cheaper solved again from nothing than continued.
  int warm_max_iterations = 200;
};

/// How a cell's min T was started.
enum class MapStart {
  Cold,          ///< from nothing: the chain's first cell, or continuation off
  Warm,          ///< from the neighbour, converged
  ColdAfterWarm, ///< the neighbour's start did not converge; solved again from nothing
  /// min T failed in the chain's pass (warm and cold, or cold); solved after it from another
  /// converged cell of the chain (mapRetrySources)
  WarmRetry,
  None,          ///< no solve (no end points, or the row of a chain without speeds)
};
const char* toString(MapStart start);  ///< "cold", "warm", "cold_after_warm", "warm_retry", "-"
/// toString's inverse (map.csv's rows read back); nothing for a text that names no start.
std::optional<MapStart> parseMapStart(const std::string& text);

struct MapCellResult {
  double speed_kmh = 0.0;                ///< NaN for the one row of a chain without speeds
  std::optional<MapObjective> objective;  ///< none for the one row of a chain without speeds
  MapCellType type;                      ///< ShiftProblem::type(), or up or down without end points
  MapCellStatus status = MapCellStatus::InvalidProblem;
  MapStart start = MapStart::None;
  std::string message;
  double duration = 0.0, sync_time = 0.0, jerk_integral = 0.0;
  double negative_dissipation_fraction = 0.0, replay_node_error = 0.0;
  /// Per element of the gearbox (its order): the energy dissipated [J] where it slips in the
  /// shift, the peak |reaction| [N·m] where it is held; NaN otherwise.
  std::vector<double> energy, peak_reaction;
  /// The loads (shift_loads.hpp): the peak |T_w| [N·m] and its time [s], the least T_w [N·m], the
  /// output speed's largest drop below its start [rad/s]; per element its peak |torque|, held or
  /// slipping [N·m]; per gearset its peak |F|. NaN without a solve.
  double peak_shaft_torque = 0.0, peak_shaft_torque_time = 0.0, shaft_torque_min = 0.0, output_speed_drop = 0.0;
  std::vector<double> peak_element_torque, peak_tooth_force;
  int iterations = 0;  ///< every solve of the result (a failed warm start included)
  int attempts = 0;
  /// 1: one phase; 2: two (the steady end reached in two stages, ShiftSolution::in_two_stages, or
  /// a skip shift in stages through an intermediate gear, ShiftSolution::stages; the message says
  /// which); 0: no solve.
  int stages = 0;
  bool finite = true;  ///< every output finite (false is a bug)
  /// The solves' wall and CPU time [s]: what the table leaves out (they depend on the machine
  /// and its load, not on the chain).
  double wall_time = 0.0, cpu_time = 0.0;
};

struct MapChainResult {
  int chain = 0;
  std::vector<MapCellResult> cells;  ///< per speed ascending, per objective (the request's order)
  /// Stopped by SIGINT/SIGTERM (core/interrupt.hpp): not a result, not to be recorded.
  bool interrupted = false;
};

/// The cells of a chain to retry after its pass, in their order: those with `retry` set (their
/// min T failed, and worthAContinuation), nearest in speed to a converged cell first, at equal
/// distance the faster first; none where no cell converged. `speeds` ascending; the three
/// vectors have the same size.
std::vector<std::size_t> mapRetryCells(const std::vector<double>& speeds, const std::vector<bool>& converged,
                                       const std::vector<bool>& retry);
/// The converged cells to retry `cell` from, in their order: nearest in speed first, at equal
/// distance the faster first (the chain's own direction); `cell` itself never.
std::vector<std::size_t> mapRetrySources(const std::vector<double>& speeds, const std::vector<bool>& converged,
                                         std::size_t cell);

/// Called after each cell (all its objectives), with the cells done so far in the chain.
using MapCellDone = std::function<void(const MapChainResult&)>;

/// Throws DomainError when an element of the shift cannot slip (a shift the model cannot make
/// at any speed); every other outcome is a status in the rows.
MapChainResult solveMapChain(const Powertrain& powertrain, const MapChain& chain,
                             const std::vector<MapObjective>& objectives, const MapSolveOptions& options,
                             const MapCellDone& cell_done = {});

}  // namespace atshift
