#include "atshift/reporting/shift_map_report.hpp"

#include <cmath>

#include "atshift/io/atomic_file.hpp"
#include "atshift/io/json_writer.hpp"

namespace atshift {
namespace {

void writeTallies(JsonWriter& json, const MapTallies& tallies, const char* key_name) {
  json.beginArray();
  for (const std::string& k : tallies.keys()) {
    const MapStatusTally& t = tallies.at(k);
    json.beginObject().key(key_name).value(k).key("solved").value(t.solved).key("not_representable")
        .value(t.not_representable).key("infeasible").value(t.infeasible).key("failed").value(t.failed).endObject();
  }
  json.endArray();
}

/// A number as the heat maps have always read it from map.csv: an empty field (not finite) is 0.
double asReadBack(double value) { return std::isfinite(value) ? value : 0.0; }

}  // namespace

void writeMapTables(const std::string& directory, const Powertrain& pt,
                    const std::vector<std::optional<MapChainRecord>>& records) {
  writeFileAtomically(directory + "/map.csv", [&](std::ostream& out) {
    out << mapTableHeader(pt) << '\n';
    for (const auto& r : records)
      for (const std::string& row : r->rows) out << row << '\n';
  });
  writeFileAtomically(directory + "/timings.csv", [&](std::ostream& out) {
    out << mapTimingHeader() << '\n';
    for (const auto& r : records)
      for (const std::string& row : r->timings) out << row << '\n';
  });
}

void writeMapSummary(const std::string& path, const Powertrain& pt, const std::vector<MapChain>& chains, int problems,
                     const MapSummary& s, const MapRunFacts& run) {
  writeFileAtomically(path, [&](std::ostream& out) {
    JsonWriter json(out);
    json.beginObject().key("powertrain").value(pt.name).key("chains").value(static_cast<int>(chains.size()));
    json.key("problems").value(problems).key("all_outputs_finite").value(s.all_outputs_finite);
    json.key("worst_negative_dissipation_fraction").value(s.worst_negative_dissipation_fraction);
    json.key("statuses").beginObject();
    for (const auto& [status, count] : s.statuses) json.key(toString(status)).value(count);
    json.endObject();
    json.key("shifts");
    writeTallies(json, s.by_shift, "shift");
    json.key("types");
    writeTallies(json, s.by_type, "type");
    json.key("min_time_iterations").beginObject().key("median").value(median(s.min_time_iterations));
    json.key("p95").value(nearestRankQuantile(s.min_time_iterations, 0.95)).key("warm_median").value(median(s.warm_iterations));
    json.key("warm_cells").value(static_cast<int>(s.warm_iterations.size())).key("cold_median").value(median(s.cold_iterations));
    json.key("cold_cells").value(static_cast<int>(s.cold_iterations.size())).endObject();
    json.key("solver_cpu_time_s").value(s.solver_cpu_time).key("this_run").beginObject().key("workers").value(run.workers);
    if (run.mpi_ranks > 0) json.key("mpi_ranks").value(run.mpi_ranks);
    json.key("chains_solved").value(run.chains_solved).key("wall_time_s").value(run.wall_time);
    json.endObject().endObject();
  });
}

std::vector<MapPlotCell> mapPlotCells(const Powertrain& pt, const std::vector<MapChain>& chains,
                                      const std::vector<std::optional<MapChainRecord>>& records) {
  std::vector<MapPlotCell> cells;
  for (const MapChain& chain : chains) {
    const std::optional<MapChainRecord>& r = records[static_cast<std::size_t>(chain.index)];
    if (!r) continue;
    for (const MapCellResult& cell : r->cells) {
      MapPlotCell c;
      c.shift = csvText(shiftLabel(pt, chain.shift));  // as map.csv writes it, as the tallies' keys
      c.demand = demandLabel(chain.pedal);
      c.objective = cell.objective;
      c.status = cell.status;
      c.grade_percent = chain.grade_percent;
      c.speed_kmh = asReadBack(cell.speed_kmh);
      c.duration = asReadBack(cell.duration);
      c.jerk_integral = asReadBack(cell.jerk_integral);
      for (double e : cell.energy) c.energy += asReadBack(e);
      c.peak_shaft_torque = asReadBack(cell.peak_shaft_torque);
      cells.push_back(c);
    }
  }
  return cells;
}

}  // namespace atshift
