#pragma once
// The shift map's tables and the record of a finished chain.
//
// map.csv, one row per cell and objective, in the map's order (shift_map_grid.hpp):
//   shift,type,pedal,grade_percent,speed_kmh,objective,status,start,duration_s,sync_time_s,
//   jerk_integral,iterations,attempts,stages,negative_dissipation_fraction,replay_node_error,finite,
//   energy_J_<element>...,peak_reaction_Nm_<element>...,message,
//   peak_shaft_torque_Nm,peak_shaft_torque_time_s,min_shaft_torque_Nm,output_speed_drop_rad_s,
//   peak_torque_Nm_<element>...,peak_tooth_force_<gearset>...
// with an energy column and a peak-reaction column per element of the gearbox (empty where the
// element does not slip, or is not held, in that shift), the loads of the solution
// (shift_loads.hpp; the loads were added after `message`, so that earlier columns keep their
// places), text quoted as RFC 4180 has it where it
// needs to be (csvText), and every number written to 17
// significant digits, so that two tables are equal as text exactly when their numbers are equal
// as doubles. The table holds only what follows from the chain: the solve times, which depend
// on the machine and its load, are in timings.csv (chain,speed_kmh,objective,wall_time_s,
// cpu_time_s) beside it.
//
// A chain record is what a worker returns and what chains/chain-<index>.txt keeps for --resume:
//   atshift-map-chain <index> <rows>
//   <rows lines of map.csv>
//   <rows lines of timings.csv>
// Read back, a record gives its lines as written (map.csv is their concatenation, to the byte)
// and its cells as structs (MapCellResult, for the summary and the plots): readMapTableRow is
// mapTableRow's inverse, field by field in the order written above, so that no reader looks a
// column up by its name. The numbers read back are the doubles written (%.17g), an empty field
// NaN; the words (type, objective, status, start) the values they name, each by the parse beside
// its toString (map_cell_status.hpp, shift_map_grid.hpp, map_chain_solver.hpp), an objective
// "-" none. A row of the table's shape whose word is not one its column holds is an InputError
// naming the file, line and column: a record edited or written by something else, said where it
// is, not taken for a result nor solved again unseen.
#include <optional>
#include <string>
#include <vector>

#include "atshift/maps/map_cell_status.hpp"
#include "atshift/maps/map_chain_solver.hpp"
#include "atshift/maps/shift_map_grid.hpp"

namespace atshift {

std::string mapTableHeader(const Powertrain& powertrain);
std::string mapTableRow(const Powertrain& powertrain, const MapChain& chain, const MapCellResult& cell);
std::string mapTimingHeader();
std::string mapTimingRow(const MapChain& chain, const MapCellResult& cell);

/// The rows a chain has in map.csv (and in timings.csv): one per speed and objective, or the one
/// row that says a chain has no speed.
int mapRowCount(const MapChain& chain, std::size_t objectives);

/// Where a row read back comes from, for the InputError of a word: a file (a chain record) and
/// its line, 1-based; "<input>" without a file.
struct MapRowPlace {
  std::string file;
  int line = 0;
};

/// The cell a row of map.csv holds (its chain's own fields, shift, pedal and grade, are not part
/// of a cell), or nothing when `row` is not a row of `powertrain`'s table: a field too many or
/// too few, a number or a yes/no that does not read back. The message comes back as written, on
/// one line. A type, objective, status or start that names none: an InputError at `place`, the
/// item its column's name.
std::optional<MapCellResult> readMapTableRow(const Powertrain& powertrain, const std::string& row,
                                             const MapRowPlace& place = {});
/// The wall and CPU times of a timings.csv row into `cell`; false when the row is not one, an
/// InputError at `place` for an objective that names none.
bool readMapTimingRow(const std::string& row, MapCellResult& cell, const MapRowPlace& place = {});

struct MapChainRecord {
  int chain = 0;
  std::vector<std::string> rows, timings;  ///< lines without their newline
  std::vector<MapCellResult> cells;        ///< the rows read back, with their times
};

/// The record of a finished (not interrupted) chain.
std::string encodeChainRecord(const Powertrain& powertrain, const MapChain& chain, const MapChainResult& result);
/// The record of `text`, or nothing when it is not a whole record of `powertrain`'s table (a
/// file cut short is never one: the row count in its first line must match, and every row must
/// read back). A word that names nothing: an InputError naming `file` and the line in it.
std::optional<MapChainRecord> decodeChainRecord(const Powertrain& powertrain, const std::string& text,
                                                const std::string& file = "");

/// A number as map.csv writes it: %.17g, empty when not finite.
std::string mapNumber(double value);

/// How a map's tallies (summary.json `shifts` and `types`, the robustness sweep's table) count a
/// row's status: solved (optimal or acceptable), not representable (the optimum needs a slip to
/// change sign), infeasible (with evidence: a minimum-violation optimum that leaves a violation,
/// an end no gear holds, no operating point, or a load limit below the cell's own start or end
/// point), failed (anything else: Ipopt's local infeasibility, which found no feasible point but
/// proves none absent, an iteration or time limit, a numerical failure, an artificial bound).
enum class StatusGroup { Solved, NotRepresentable, Infeasible, Failed };
StatusGroup statusGroup(MapCellStatus status);
/// A text field as map.csv writes it (RFC 4180): on one line (newlines become spaces), and in
/// double quotes, its quotes doubled, when it holds a comma or a quote.
std::string csvText(const std::string& text);

}  // namespace atshift
