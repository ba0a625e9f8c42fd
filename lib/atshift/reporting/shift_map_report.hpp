#pragma once
// The files of a finished shift map, written from its records (maps/map_store.hpp) and their
// summary (maps/map_summary.hpp), each atomically (io/atomic_file.hpp):
//   map.csv       the header and every record's rows, in the map's order (shift_map_table.hpp)
//   timings.csv   the same for the solve times
//   summary.json  {powertrain, chains, problems, all_outputs_finite,
//                  worst_negative_dissipation_fraction, statuses: {name: rows},
//                  shifts: [{shift, solved, not_representable, infeasible, failed}], types: [...],
//                  min_time_iterations: {median, p95, warm_median, warm_cells, cold_median,
//                  cold_cells}, solver_cpu_time_s, this_run: {workers, mpi_ranks (under MPI),
//                  chains_solved, wall_time_s}}
// and the cells that the heat maps draw (shift_map_plots.hpp).
#include <optional>
#include <string>
#include <vector>

#include "atshift/maps/map_summary.hpp"
#include "atshift/maps/shift_map_grid.hpp"
#include "atshift/maps/shift_map_table.hpp"
#include "atshift/reporting/shift_map_plots.hpp"

namespace atshift {

/// DIR/map.csv and DIR/timings.csv from every chain's record (`records` per chain, all kept).
void writeMapTables(const std::string& directory, const Powertrain& powertrain,
                    const std::vector<std::optional<MapChainRecord>>& records);

/// What summary.json says of the run that finished the map (not of the map: a resumed map's
/// tables are the same, its runs differ).
struct MapRunFacts {
  int workers = 1;        ///< solvers: worker processes and the other ranks
  int mpi_ranks = 0;      ///< the launch's ranks, 0 when not under MPI
  int chains_solved = 0;  ///< by this run (the others were on disk)
  double wall_time = 0.0; ///< [s]
};

void writeMapSummary(const std::string& path, const Powertrain& powertrain, const std::vector<MapChain>& chains,
                     int problems, const MapSummary& summary, const MapRunFacts& run);

/// The cells of the heat maps, in the map's order, each with its numbers as the table reads
/// back (a value left empty there, not finite, drawn as 0; the energy summed over the elements
/// that slip).
std::vector<MapPlotCell> mapPlotCells(const Powertrain& powertrain, const std::vector<MapChain>& chains,
                                      const std::vector<std::optional<MapChainRecord>>& records);

}  // namespace atshift
