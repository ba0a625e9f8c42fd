#pragma once
// How a cell of a shift map ended and what kind of shift it is, as values (issue 33): the
// library compares these, never their text. The text is map.csv's `status` and `type` columns
// (shift_map_table.hpp), written by toString and read back by the parse beside it, the one pair
// that the table, the chain records a resume reads back and the records the workers and ranks
// send (map_run.hpp) all go through, so that what is written reads back as the value it was.
#include <optional>
#include <string>
#include <vector>

#include "atshift/ocp/solver_result.hpp"
#include "atshift/optimization/shift_type.hpp"

namespace atshift {

/// Every status a row of a map can have: the solver's (ocp::SolveStatus, one each, written by its
/// name), and the map's own verdicts without a solve of the cell's problem as posed.
enum class MapCellStatus {
  Optimal,
  AcceptableLevel,
  LocalInfeasibility,
  Infeasible,
  MaximumIterations,
  MaximumTime,
  Interrupted,
  NumericalFailure,
  InvalidProblem,
  AtArtificialBound,
  /// min T's optimum needs a slip to change sign (ShiftSolution::not_representable); the solver's
  /// own status is that of the failed solve.
  NotRepresentable,
  /// No steady operating point at the cell's start or end, or a chain without speeds (its one row).
  NoOperatingPoint,
  /// A load limit that the cell's own start or end point exceeds (LoadLimitBelowEnd).
  LoadLimitBelowEnd,
};
/// Every MapCellStatus, in the enum's order.
inline constexpr MapCellStatus kMapCellStatuses[] = {
    MapCellStatus::Optimal,           MapCellStatus::AcceptableLevel,  MapCellStatus::LocalInfeasibility,
    MapCellStatus::Infeasible,        MapCellStatus::MaximumIterations, MapCellStatus::MaximumTime,
    MapCellStatus::Interrupted,       MapCellStatus::NumericalFailure, MapCellStatus::InvalidProblem,
    MapCellStatus::AtArtificialBound, MapCellStatus::NotRepresentable, MapCellStatus::NoOperatingPoint,
    MapCellStatus::LoadLimitBelowEnd,
};

/// The solver's status as a cell's.
MapCellStatus mapCellStatus(ocp::SolveStatus status);
/// A solution's: NotRepresentable where it is, otherwise its solver's (as ShiftSolution::statusName).
inline MapCellStatus mapCellStatus(ocp::SolveStatus solver_status, bool not_representable) {
  return not_representable ? MapCellStatus::NotRepresentable : mapCellStatus(solver_status);
}
/// The name map.csv writes: the solver's statuses by ocp::toString ("optimal", "acceptable",
/// "iteration_limit", ...), then "not_representable", "no_operating_point", "load_limit_below_end".
const char* toString(MapCellStatus status);
/// toString's inverse; nothing for a text that names no status.
std::optional<MapCellStatus> parseMapCellStatus(const std::string& text);

/// A row's kind of shift: the ShiftType of a cell with end points; for a cell without (no start,
/// so neither power-on nor power-off), only whether the shift is up or down.
struct MapCellType {
  std::optional<ShiftType> type;  ///< none where the cell has no end points
  bool upshift = true;            ///< type's direction, where there is a type
  bool operator==(const MapCellType& other) const { return type == other.type && upshift == other.upshift; }
  bool operator!=(const MapCellType& other) const { return !(*this == other); }
};
MapCellType mapCellType(ShiftType type);
MapCellType mapCellTypeWithoutEndPoints(bool upshift);
/// Every type a row can have: the four ShiftTypes, then without end points up and down.
std::vector<MapCellType> mapCellTypes();
/// toString(ShiftType) ("power-on upshift", ...), or "no end points: upshift" / "no end points:
/// downshift".
std::string toString(const MapCellType& type);
/// toString's inverse; nothing for a text that names no type.
std::optional<MapCellType> parseMapCellType(const std::string& text);

}  // namespace atshift
