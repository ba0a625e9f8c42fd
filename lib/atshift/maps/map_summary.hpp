#pragma once
// The summary of a finished map, from its cells (MapCellResult, as the chain records read back):
// what summary.json holds and `atshift map` prints.
// - statuses: how many rows ended in each status;
// - the tallies solved / not representable / infeasible / failed (statusGroup) per shift, with
//   its demand and grade where they are not road load on a level road ("4-5 pedal 0.5 grade
//   2 %"), and per shift type: the robustness sweep's table;
// - min T's iterations over its optimal cells (median, nearest-rank p95) and the continuation's
//   effect: the median over the cells warm-started from their neighbour against the others;
// - whether every output was finite, the worst negative dissipation of a solved cell (the
//   replay's check that friction never motors), and the solvers' CPU time.
#include <map>
#include <string>
#include <vector>

#include "atshift/maps/map_cell_status.hpp"
#include "atshift/maps/map_chain_solver.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/maps/shift_map_table.hpp"

namespace atshift {

/// The solved / not representable / infeasible / failed counts of a group of rows.
struct MapStatusTally {
  int solved = 0, not_representable = 0, infeasible = 0, failed = 0;
  void count(MapCellStatus status);
};

/// Tallies by a key, in the order the keys first appear.
class MapTallies {
 public:
  void count(const std::string& key, MapCellStatus status);
  const std::vector<std::string>& keys() const { return keys_; }
  const MapStatusTally& at(const std::string& key) const { return by_key_.at(key); }

 private:
  std::vector<std::string> keys_;
  std::map<std::string, MapStatusTally> by_key_;
};

/// Statuses in the order of their names (toString): summary.json's and the command line's order.
struct MapStatusByName {
  bool operator()(MapCellStatus a, MapCellStatus b) const;
};

struct MapSummary {
  std::map<MapCellStatus, int, MapStatusByName> statuses;  ///< rows per status, by name
  MapTallies by_shift, by_type;
  /// min T's iterations over its optimal cells; split by start: from the neighbour (warm), and
  /// every other start (cold, cold after warm, a retry).
  std::vector<double> min_time_iterations, warm_iterations, cold_iterations;
  bool all_outputs_finite = true;
  double worst_negative_dissipation_fraction = 0.0;  ///< over the solved cells
  double solver_cpu_time = 0.0;                      ///< [s], every cell's solves

  /// Counts `cell`, a cell of the chain whose tallies go under `shift_key` (mapTallyKey).
  void add(const std::string& shift_key, const MapCellResult& cell);
};

/// The key of a chain's cells in the tallies per shift: the shift as map.csv writes it, then
/// " pedal P" and " grade G %" where it has a pedal position and a grade.
std::string mapTallyKey(const Powertrain& powertrain, const MapChain& chain);

/// The summary of every record kept, in the map's order (`records` per chain, as MapStore's).
MapSummary summarizeMap(const Powertrain& powertrain, const std::vector<MapChain>& chains,
                        const std::vector<std::optional<MapChainRecord>>& records);

/// The median of `values` (the mean of the middle two for an even count); NaN for none.
double median(std::vector<double> values);
/// The p-quantile by the nearest rank: the smallest value with at least p of them at or below
/// it; NaN for none.
double nearestRankQuantile(std::vector<double> values, double p);

}  // namespace atshift
