#include "atshift/maps/shift_map_table.hpp"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "atshift/core/input_error.hpp"
#include "atshift/io/json_writer.hpp"

namespace atshift {

std::string mapNumber(double value) { return std::isfinite(value) ? JsonWriter::number(value) : std::string(); }

namespace {

/// The objective as map.csv and timings.csv write it: its name, "-" for the row of a chain
/// without speeds.
constexpr const char* kNoObjective = "-";
std::string objectiveText(const std::optional<MapObjective>& objective) {
  return objective ? toString(*objective) : kNoObjective;
}

}  // namespace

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
  out << csvText(shiftLabel(pt, chain.shift)) << ',' << csvText(toString(c.type)) << ',' << demandLabel(chain.pedal)
      << ',' << mapNumber(chain.grade_percent) << ',' << mapNumber(c.speed_kmh) << ',' << objectiveText(c.objective)
      << ',' << toString(c.status) << ',' << toString(c.start) << ',' << mapNumber(c.duration) << ','
      << mapNumber(c.sync_time) << ',' << mapNumber(c.jerk_integral) << ',' << c.iterations << ',' << c.attempts << ','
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

int mapRowCount(const MapChain& chain, std::size_t objectives) {
  return chain.speeds.empty() ? 1 : static_cast<int>(chain.speeds.size() * objectives);
}

namespace {

/// The fields of a line as csvText writes them: split at the commas outside double quotes, a
/// quoted field without its quotes and with its doubled quotes single; nothing when a quote is
/// out of place.
std::optional<std::vector<std::string>> csvFields(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t i = 0;
  for (;;) {
    std::string field;
    if (i < line.size() && line[i] == '"') {
      for (++i;; ++i) {
        if (i >= line.size()) return std::nullopt;  // no closing quote
        if (line[i] == '"' && (i + 1 >= line.size() || line[i + 1] != '"')) break;
        if (line[i] == '"') ++i;  // a doubled quote
        field += line[i];
      }
      ++i;  // the closing quote
      if (i < line.size() && line[i] != ',') return std::nullopt;
    } else {
      for (; i < line.size() && line[i] != ','; ++i) {
        if (line[i] == '"') return std::nullopt;
        field += line[i];
      }
    }
    fields.push_back(std::move(field));
    if (i >= line.size()) return fields;
    ++i;  // the comma
  }
}

/// "a, b or c": the names of `values`, for an error's expectation.
template <class Values>
std::string namesOf(const Values& values) {
  std::vector<std::string> names;
  for (const auto& v : values) names.push_back(toString(v));
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i)
    text += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return text;
}

/// Reads the fields of a row in their order; ok() stays true while each reads back as what the
/// writer writes there (mapNumber, a count, yes or no); a word that names nothing its column
/// holds is an InputError at `place`, the item the column's name.
class FieldReader {
 public:
  FieldReader(std::vector<std::string> fields, const MapRowPlace& place) : fields_(std::move(fields)), place_(place) {}
  bool ok() const { return ok_; }
  const std::string& text() { return fields_[next_++]; }  // the caller checked the field count
  /// mapNumber's inverse: empty is NaN, anything else a finite number written whole.
  double number() {
    const std::string& t = text();
    if (t.empty()) return std::numeric_limits<double>::quiet_NaN();
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    ok_ = ok_ && end == t.c_str() + t.size() && std::isfinite(v);
    return v;
  }
  /// A count written by operator<< or std::to_string; `empty` where the writer leaves it out.
  int count(int empty = INT_MIN) {
    const std::string& t = text();
    if (t.empty() && empty != INT_MIN) return empty;
    char* end = nullptr;
    errno = 0;
    const long v = t.empty() ? 0 : std::strtol(t.c_str(), &end, 10);
    ok_ = ok_ && !t.empty() && end == t.c_str() + t.size() && errno == 0 && v >= INT_MIN && v <= INT_MAX;
    return static_cast<int>(v);
  }
  MapStart start() {
    const std::string& t = text();
    if (std::optional<MapStart> s = parseMapStart(t)) return *s;
    throw wrongWord("start", t,
                    namesOf(std::vector<MapStart>{MapStart::Cold, MapStart::Warm, MapStart::ColdAfterWarm,
                                                  MapStart::WarmRetry, MapStart::None}));
  }
  MapCellStatus status() {
    const std::string& t = text();
    if (std::optional<MapCellStatus> s = parseMapCellStatus(t)) return *s;
    throw wrongWord("status", t, namesOf(kMapCellStatuses));
  }
  MapCellType type() {
    const std::string& t = text();
    if (std::optional<MapCellType> type = parseMapCellType(t)) return *type;
    throw wrongWord("type", t, namesOf(mapCellTypes()));
  }
  /// A name, or none for "-".
  std::optional<MapObjective> objective() {
    const std::string& t = text();
    if (t == kNoObjective) return std::nullopt;
    if (std::optional<MapObjective> o = parseMapObjective(t)) return o;
    throw wrongWord("objective", t,
                    namesOf(std::vector<MapObjective>{MapObjective::MinTime, MapObjective::ZeroJerk}) + " or " +
                        kNoObjective);
  }
  bool yesNo() {
    const std::string& t = text();
    ok_ = ok_ && (t == "yes" || t == "no");
    return t == "yes";
  }
  std::vector<double> numbers(std::size_t n) {
    std::vector<double> v(n);
    for (double& x : v) x = number();
    return v;
  }

 private:
  /// The word of the field just read (column next_, 1-based) named none of `expected`.
  InputError wrongWord(const char* column, const std::string& word, const std::string& expected) const {
    return InputError(place_.file, place_.line, column,
                      "column " + std::to_string(next_) + ": expected " + expected + ", got '" + word + "'");
  }

  std::vector<std::string> fields_;
  const MapRowPlace& place_;
  std::size_t next_ = 0;
  bool ok_ = true;
};

}  // namespace

std::optional<MapCellResult> readMapTableRow(const Powertrain& pt, const std::string& row, const MapRowPlace& place) {
  const std::size_t elements = pt.gearbox().elements.size(), gearsets = pt.gearbox().gearsets.size();
  std::optional<std::vector<std::string>> fields = csvFields(row);
  if (!fields || fields->size() != 17 + 3 * elements + 5 + gearsets) return std::nullopt;  // mapTableHeader's columns
  FieldReader f(std::move(*fields), place);
  MapCellResult c;
  f.text();  // the shift: the chain's
  c.type = f.type();
  f.text();  // the pedal and the grade: the chain's
  f.number();
  c.speed_kmh = f.number();
  c.objective = f.objective();
  c.status = f.status();
  c.start = f.start();
  c.duration = f.number();
  c.sync_time = f.number();
  c.jerk_integral = f.number();
  c.iterations = f.count();
  c.attempts = f.count();
  c.stages = f.count(0);
  c.negative_dissipation_fraction = f.number();
  c.replay_node_error = f.number();
  c.finite = f.yesNo();
  c.energy = f.numbers(elements);
  c.peak_reaction = f.numbers(elements);
  c.message = f.text();
  c.peak_shaft_torque = f.number();
  c.peak_shaft_torque_time = f.number();
  c.shaft_torque_min = f.number();
  c.output_speed_drop = f.number();
  c.peak_element_torque = f.numbers(elements);
  c.peak_tooth_force = f.numbers(gearsets);
  if (!f.ok()) return std::nullopt;
  return c;
}

bool readMapTimingRow(const std::string& row, MapCellResult& cell, const MapRowPlace& place) {
  std::optional<std::vector<std::string>> fields = csvFields(row);
  if (!fields || fields->size() != 5) return false;  // mapTimingHeader's columns
  FieldReader f(std::move(*fields), place);
  f.count();  // chain, speed and objective: the row's in map.csv
  f.number();
  f.objective();
  const double wall = f.number(), cpu = f.number();
  if (!f.ok()) return false;
  cell.wall_time = wall;
  cell.cpu_time = cpu;
  return true;
}

StatusGroup statusGroup(MapCellStatus status) {
  switch (status) {
    case MapCellStatus::Optimal:
    case MapCellStatus::AcceptableLevel: return StatusGroup::Solved;
    case MapCellStatus::NotRepresentable: return StatusGroup::NotRepresentable;
    case MapCellStatus::Infeasible:
    case MapCellStatus::NoOperatingPoint:
    case MapCellStatus::LoadLimitBelowEnd: return StatusGroup::Infeasible;
    case MapCellStatus::LocalInfeasibility:
    case MapCellStatus::MaximumIterations:
    case MapCellStatus::MaximumTime:
    case MapCellStatus::Interrupted:
    case MapCellStatus::NumericalFailure:
    case MapCellStatus::InvalidProblem:
    case MapCellStatus::AtArtificialBound: return StatusGroup::Failed;
  }
  return StatusGroup::Failed;
}

std::string mapTimingHeader() { return "chain,speed_kmh,objective,wall_time_s,cpu_time_s"; }

std::string mapTimingRow(const MapChain& chain, const MapCellResult& c) {
  return std::to_string(chain.index) + ',' + mapNumber(c.speed_kmh) + ',' + objectiveText(c.objective) + ',' +
         mapNumber(c.wall_time) + ',' + mapNumber(c.cpu_time);
}

std::string encodeChainRecord(const Powertrain& pt, const MapChain& chain, const MapChainResult& result) {
  std::string text = "atshift-map-chain " + std::to_string(chain.index) + ' ' + std::to_string(result.cells.size()) + '\n';
  for (const MapCellResult& c : result.cells) text += mapTableRow(pt, chain, c) + '\n';
  for (const MapCellResult& c : result.cells) text += mapTimingRow(chain, c) + '\n';
  return text;
}

std::optional<MapChainRecord> decodeChainRecord(const Powertrain& pt, const std::string& text, const std::string& file) {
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
    const MapRowPlace place{file, static_cast<int>(i) + 2};  // after the record's first line
    if (i < rows) {
      std::optional<MapCellResult> cell = readMapTableRow(pt, line, place);
      if (!cell) return std::nullopt;
      record.cells.push_back(std::move(*cell));
      record.rows.push_back(line);
    } else {
      if (!readMapTimingRow(line, record.cells[static_cast<std::size_t>(i - rows)], place)) return std::nullopt;
      record.timings.push_back(line);
    }
  }
  if (in.peek() != std::char_traits<char>::eof()) return std::nullopt;
  return record;
}

}  // namespace atshift
