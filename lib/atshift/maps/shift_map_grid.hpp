#pragma once
// A shift map's grid (issue 14): every shift asked for × driver demand (road load or a pedal
// position) × road grade × vehicle speed, each cell solved for the objectives asked for. The
// unit of work is a chain: the cells of one shift, demand and grade over the speeds, solved from
// the highest speed down, each warm-started from its faster neighbour (map_chain_solver.hpp). A chain's result
// depends on nothing but the chain, so the map is the same whoever solves which chain.
//
// The chains are ordered shift by shift (in the order asked for), then demand, then grade; the
// cells of a chain by speed. That order is the map's (map.csv's rows).
#include <optional>
#include <string>
#include <vector>

#include "atshift/gearbox/gear_table.hpp"
#include "atshift/powertrain/powertrain.hpp"

namespace atshift {

enum class MapObjective {
  MinTime,  ///< min t_f (ShiftOptimizer::minTime)
  /// The end of the trade-off front, the shortest shift without jerk (ShiftOptimizer::endOfFront),
  /// from the same cell's min T.
  ZeroJerk,
};
const char* toString(MapObjective objective);  ///< "min-time", "zero-jerk"
/// toString's inverse (map.csv's rows, --objectives); nothing for a text that names no objective.
std::optional<MapObjective> parseMapObjective(const std::string& text);

struct ShiftMapRequest {
  std::vector<Shift> shifts;
  std::vector<std::optional<double>> pedals{std::nullopt};  ///< empty optional: road load
  std::vector<double> grades{0.0};                          ///< road grade [%]
  /// The speeds [km/h] of every chain; when empty, speed_count speeds spread over each chain's
  /// reachable range (reachableSpeedRange, speedsAcross).
  std::vector<double> speeds;
  int speed_count = 5;
  std::vector<MapObjective> objectives{MapObjective::MinTime, MapObjective::ZeroJerk};
};

struct MapChain {
  int index = 0;  ///< in the map's order
  Shift shift;
  std::optional<double> pedal;
  double grade_percent = 0.0;
  std::vector<double> speeds;  ///< ascending; empty when no speed has end points in both gears
};

/// The chains of the request, in the map's order. With speeds given, they are sorted and
/// de-duplicated; a chain with a speed count whose reachable range is empty keeps no speed (its
/// one row says so). Throws std::invalid_argument on an empty list, a speed count outside
/// [1, kMaxSpeedsPerChain], a speed, pedal or grade outside its range (the item named).
std::vector<MapChain> mapChains(const Powertrain& powertrain, const ShiftMapRequest& request);
inline constexpr int kMaxSpeedsPerChain = 200;

/// "1-2" (the gears' names), for rows and messages.
std::string shiftLabel(const Powertrain& powertrain, const Shift& shift);
/// "road" or the pedal position as map.csv writes it.
std::string demandLabel(const std::optional<double>& pedal);

}  // namespace atshift
