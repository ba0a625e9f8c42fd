#include "grid_arguments.hpp"

#include <cstdlib>
#include <sstream>

#include "atshift/core/input_error.hpp"
#include "shift_arguments.hpp"

namespace atshift::cli {

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::vector<const Shift*> selectShifts(const Powertrain& pt, const GearTable& table, const std::string& text,
                                       const char* option) {
  std::vector<const Shift*> shifts;
  if (text == "up") {
    for (const Shift& s : table.upshifts) shifts.push_back(&s);
  } else if (text == "down") {
    for (const Shift& s : table.upshifts)
      for (const Shift& t : table.shifts)
        if (t.from == s.to && t.to == s.from) shifts.push_back(&t);
  } else if (text == "skip" || text == "all") {
    for (const Shift& t : table.shifts)
      if (text == "all" || t.skip) shifts.push_back(&t);
  } else {
    for (const std::string& name : splitList(text)) {
      try {
        shifts.push_back(&parseShift(pt, table, name));
      } catch (const InputError& e) {
        throw InputError("command line", 0, option, e.detail());
      }
    }
  }
  if (shifts.empty()) throw InputError("command line", 0, option, "'" + text + "' selects no shift of " + pt.gearbox_file);
  return shifts;
}

namespace {
/// The whole of `item` as a number, or InputError naming the option.
double numberOf(const std::string& item, const char* option, const char* expected) {
  char* end = nullptr;
  const double value = std::strtod(item.c_str(), &end);
  if (end == item.c_str() || *end != '\0')
    throw InputError("command line", 0, option, std::string("expected ") + expected + ", got '" + item + "'");
  return value;
}
}  // namespace

std::vector<std::optional<double>> parsePedals(const std::string& text, const char* option) {
  std::vector<std::optional<double>> pedals;
  for (const std::string& item : splitList(text)) {
    if (item == "road") {
      pedals.push_back(std::nullopt);
      continue;
    }
    const double p = numberOf(item, option, "'road' or a pedal position in [0, 1]");
    checkOption(p, option, kPedal);
    pedals.push_back(p);
  }
  if (pedals.empty()) throw InputError("command line", 0, option, "expected at least one of road, 0..1");
  return pedals;
}

std::vector<double> parseNumbers(const std::string& text, const char* option, const OptionRange& range) {
  std::vector<double> values;
  for (const std::string& item : splitList(text)) {
    const double v = numberOf(item, option, "a number");
    checkOption(v, option, range);
    values.push_back(v);
  }
  if (values.empty()) throw InputError("command line", 0, option, "expected at least one value, got '" + text + "'");
  return values;
}

}  // namespace atshift::cli
