#include "atshift/formats/control_history_csv.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include "atshift/core/input_error.hpp"
#include "atshift/numerics/units.hpp"

namespace atshift {

ControlHistory readControlHistoryCsv(const std::string& path, const Gearbox& gearbox, double fuel_max) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open control history for reading");
  ControlHistory history;
  std::string line;
  int line_number = 0;
  std::vector<std::vector<double>> rows;
  auto split = [](const std::string& text) {
    std::vector<std::string> cells;
    std::stringstream stream(text);
    for (std::string cell; std::getline(stream, cell, ',');) {
      const auto first = cell.find_first_not_of(" \t\r");
      const auto last = cell.find_last_not_of(" \t\r");
      cells.push_back(first == std::string::npos ? "" : cell.substr(first, last - first + 1));
    }
    return cells;
  };
  bool have_header = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    if (!have_header) {
      if (cells.size() < 2 || cells[0] != "t" || cells[1] != "u_f")
        throw InputError(path, line_number, "header",
                         "expected the header 't,u_f,<element>,...' (torques) or 't,u_f,<element>_pressure,...' "
                         "(pressure commands)");
      static const std::string kPressureSuffix = "_pressure";
      for (std::size_t c = 2; c < cells.size(); ++c) {
        // An element's own name is a torque column; its name and "_pressure" a pressure command.
        int e = gearbox.findElement(cells[c]);
        bool pressure = false;
        if (e < 0 && cells[c].size() > kPressureSuffix.size() &&
            cells[c].compare(cells[c].size() - kPressureSuffix.size(), kPressureSuffix.size(), kPressureSuffix) == 0) {
          e = gearbox.findElement(cells[c].substr(0, cells[c].size() - kPressureSuffix.size()));
          pressure = e >= 0;
        }
        if (e < 0) throw InputError(path, line_number, "header", "unknown shift element '" + cells[c] + "'");
        if (history.columnOf(e) >= 0) throw InputError(path, line_number, "header", "element '" + cells[c] + "' given twice");
        if (c > 2 && pressure != history.pressure_commands)
          throw InputError(path, line_number, "header",
                           "column '" + cells[c] + "': expected every element column to be a torque (<element>) or "
                           "every one a pressure command (<element>_pressure), not both");
        if (pressure && !gearbox.elements[e].actuator)
          throw InputError(path, line_number, "header",
                           "column '" + cells[c] + "': shift element " + gearbox.elements[e].name +
                               " has no actuator in its gearbox file, so it takes a torque, not a pressure command");
        history.pressure_commands = pressure;
        history.elements.push_back(e);
      }
      have_header = true;
      continue;
    }
    if (static_cast<int>(cells.size()) != 1 + history.columns())
      throw InputError(path, line_number, "row", "expected " + std::to_string(1 + history.columns()) +
                                                     " values, got " + std::to_string(cells.size()));
    std::vector<double> row;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      const double value = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || *end != '\0' || !std::isfinite(value))
        throw InputError(path, line_number, "column " + std::to_string(c + 1),
                         "expected a finite number, got '" + cells[c] + "'");
      row.push_back(value);
    }
    auto text = [](double v) {
      std::ostringstream out;
      out << v;
      return out.str();
    };
    if (row[0] < 0.0) throw InputError(path, line_number, "t", "expected a time >= 0 s, got " + text(row[0]));
    if (!history.times.empty() && !(row[0] > history.times.back()))
      throw InputError(path, line_number, "t", "times must be strictly increasing");
    if (row[1] < 0.0 || row[1] > fuel_max)
      throw InputError(path, line_number, "u_f",
                       "expected a fuel mass in [0, " + text(fuel_max) + "] mg (the engine's fuel_max), got " + text(row[1]));
    for (std::size_t k = 0; k < history.elements.size(); ++k) {
      const ShiftElement& element = gearbox.elements[static_cast<std::size_t>(history.elements[k])];
      if (history.pressure_commands) {
        const double p_max = element.actuator->max_pressure / kPascalPerBar;
        if (row[2 + k] < 0.0 || row[2 + k] > p_max)
          throw InputError(path, line_number, element.name + "_pressure",
                           "expected a pressure command in [0, " + text(p_max) + "] bar (the actuator's max_pressure), got " +
                               text(row[2 + k]));
        continue;
      }
      if (std::abs(row[2 + k]) > element.capacity)
        throw InputError(path, line_number, element.name,
                         "torque " + text(row[2 + k]) + " N·m exceeds the capacity of " + element.name + " (" +
                             text(element.capacity) + " N·m)");
    }
    history.times.push_back(row[0]);
    rows.push_back(row);
  }
  if (rows.empty()) throw InputError(path, line_number, "", "expected at least one row of controls");
  history.values.resize(static_cast<int>(rows.size()), history.columns());
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < history.columns(); ++c) history.values(static_cast<int>(r), c) = rows[r][c + 1];
  return history;
}

}  // namespace atshift
