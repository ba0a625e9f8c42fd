#pragma once
// Pictures of a shift map (issue 14): heat maps of the duration, the jerk integral, the energy
// dissipated and the peak drive-shaft torque |T_w| (issue 32), over speed × grade per shift, demand and objective where the map has several
// grades, otherwise over speed × pedal per shift and objective (road load drawn below pedal 0),
// with the cells that did not solve marked ×; and an index page of them (plots/index.html).
#include <optional>
#include <string>
#include <vector>

#include "atshift/maps/map_cell_status.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/maps/shift_map_table.hpp"

namespace atshift {

struct MapPlotCell {
  std::string shift, demand;              ///< as map.csv writes them; demand: "road" or the pedal position
  std::optional<MapObjective> objective;  ///< none for the row of a chain without speeds (not drawn)
  MapCellStatus status = MapCellStatus::InvalidProblem;
  double grade_percent = 0.0, speed_kmh = 0.0;
  double duration = 0.0, jerk_integral = 0.0, energy = 0.0;  ///< energy: over every slipping element [J]
  double peak_shaft_torque = 0.0;  ///< peak |T_w| [N·m] (shift_loads.hpp)
  bool solved() const { return statusGroup(status) == StatusGroup::Solved; }
};

/// Writes DIR/plots/<name>.png per picture and DIR/plots/index.html; returns the PNGs' names
/// (relative to DIR/plots), empty when gnuplot is missing or nothing could be drawn.
std::vector<std::string> writeShiftMapPlots(const std::vector<MapPlotCell>& cells, const std::string& dir);

}  // namespace atshift
