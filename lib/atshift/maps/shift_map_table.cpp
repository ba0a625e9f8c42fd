#include "atshift/maps/shift_map_table.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "atshift/io/json_writer.hpp"

namespace atshift {

std::string mapNumber(double value) { return std::isfinite(value) ? JsonWriter::number(value) : std::string(); }

std::string csvText(const std::string& text) {
  std::string one_line = text;
  for (char& c : one_line)
    if (c == '\n' || c == '\r') c = ' ';
  if (one_line.find_first_of(",\"") == std::string::npos) return one_line;
  std::string quoted = "\"";
  for (char c : one_line) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

std::string mapTableHeader(const Powertrain& pt) {
  std::string h =
      "shift,type,pedal,grade_percent,speed_kmh,objective,status,start,duration_s,sync_time_s,jerk_integral,iterations,"
      "attempts,stages,negative_dissipation_fraction,replay_node_error,finite";
  for (const auto& e : pt.gearbox().elements) h += "," + csvText("energy_J_" + e.name);
  for (const auto& e : pt.gearbox().elements) h += "," + csvText("peak_reaction_Nm_" + e.name);
  h += ",message,peak_shaft_torque_Nm,peak_shaft_torque_time_s,min_shaft_torque_Nm,output_speed_drop_rad_s";
  for (const auto& e : pt.gearbox().elements) h += "," + csvText("peak_torque_Nm_" + e.name);
  for (const auto& set : pt.gearbox().gearsets) h += "," + csvText("peak_tooth_force_" + set.name);
  return h;
}

std::string mapTableRow(const Powertrain& pt, const MapChain& chain, const MapCellResult& c) {
  std::ostringstream out;
  out << csvText(shiftLabel(pt, chain.shift)) << ',' << csvText(c.type) << ',' << demandLabel(chain.pedal) << ','
      << mapNumber(chain.grade_percent) << ',' << mapNumber(c.speed_kmh) << ',' << c.objective << ',' << c.status << ','
      << toString(c.start) << ',' << mapNumber(c.duration) << ',' << mapNumber(c.sync_time) << ','
      << mapNumber(c.jerk_integral) << ',' << c.iterations << ',' << c.attempts << ','
      << (c.stages > 0 ? std::to_string(c.stages) : std::string()) << ',' << mapNumber(c.negative_dissipation_fraction)
      << ',' << mapNumber(c.replay_node_error) << ',' << (c.finite ? "yes" : "no");
  for (double e : c.energy) out << ',' << mapNumber(e);
  for (double p : c.peak_reaction) out << ',' << mapNumber(p);
  out << ',' << csvText(c.message);
  out << ',' << mapNumber(c.peak_shaft_torque) << ',' << mapNumber(c.peak_shaft_torque_time) << ','
      << mapNumber(c.shaft_torque_min) << ',' << mapNumber(c.output_speed_drop);
  for (double p : c.peak_element_torque) out << ',' << mapNumber(p);
  for (double p : c.peak_tooth_force) out << ',' << mapNumber(p);
  return out.str();
}

StatusGroup statusGroup(const std::string& status) {
  if (status == "optimal" || status == "acceptable") return StatusGroup::Solved;
  if (status == "not_representable") return StatusGroup::NotRepresentable;
  if (status == "infeasible" || status == "no_operating_point" || status == "load_limit_below_end") return StatusGroup::Infeasible;
  return StatusGroup::Failed;
}

std::string mapTimingHeader() { return "chain,speed_kmh,objective,wall_time_s,cpu_time_s"; }

std::string mapTimingRow(const MapChain& chain, const MapCellResult& c) {
  return std::to_string(chain.index) + ',' + mapNumber(c.speed_kmh) + ',' + c.objective + ',' + mapNumber(c.wall_time) +
         ',' + mapNumber(c.cpu_time);
}

std::string encodeChainRecord(const Powertrain& pt, const MapChain& chain, const MapChainResult& result) {
  std::string text = "atshift-map-chain " + std::to_string(chain.index) + ' ' + std::to_string(result.cells.size()) + '\n';
  for (const MapCellResult& c : result.cells) text += mapTableRow(pt, chain, c) + '\n';
  for (const MapCellResult& c : result.cells) text += mapTimingRow(chain, c) + '\n';
  return text;
}

std::optional<MapChainRecord> decodeChainRecord(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  MapChainRecord record;
  long rows = -1;
  char tag[32] = {0};
  int consumed = 0;
  if (std::sscanf(line.c_str(), "%31s %d %ld%n", tag, &record.chain, &rows, &consumed) != 3 ||
      std::string(tag) != "atshift-map-chain" || consumed != static_cast<int>(line.size()) || rows < 0 ||
      record.chain < 0)
    return std::nullopt;
  for (long i = 0; i < 2 * rows; ++i) {
    if (!std::getline(in, line) || in.eof()) return std::nullopt;  // every line ends with its newline
    (i < rows ? record.rows : record.timings).push_back(line);
  }
  if (in.peek() != std::char_traits<char>::eof()) return std::nullopt;
  return record;
}

}  // namespace atshift
