#include "atshift/formats/gearbox_writer.hpp"

#include <sstream>

#include "atshift/io/json_writer.hpp"

namespace atshift {
namespace {
// YAML flow scalars: JSON-quoted strings are valid YAML and keep names like "1" as strings.
std::string quoted(const std::string& text) { return JsonWriter::escape(text); }
std::string body(const Gearbox& gearbox, int index) {
  return index == kHousing ? std::string("housing") : quoted(gearbox.bodies[index].name);
}
std::string list(const std::vector<double>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + JsonWriter::number(values[i]);
  return text + "]";
}
}  // namespace

std::string gearboxToYaml(const Gearbox& gearbox, const std::string& header) {
  std::ostringstream out;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) out << "# " << line << '\n';
  out << "format: atshift-gearbox/1\n";
  out << "name: " << quoted(gearbox.name) << '\n';
  out << "input: " << body(gearbox, gearbox.input) << '\n';
  out << "output: " << body(gearbox, gearbox.output) << '\n';
  out << "bodies:\n";
  for (const Body& b : gearbox.bodies) out << "  " << quoted(b.name) << ": " << JsonWriter::number(b.inertia) << '\n';
  out << "gearsets:\n";
  for (const Gearset& set : gearbox.gearsets) {
    out << "  " << quoted(set.name) << ": {";
    if (set.type == GearsetType::DoublePinion) out << "type: double_pinion, ";
    out << "sun: " << body(gearbox, set.sun) << ", ring: " << body(gearbox, set.ring)
        << ", carrier: " << body(gearbox, set.carrier) << ", ";
    if (set.given_as_teeth)
      out << "teeth: {sun: " << set.sun_teeth << ", ring: " << set.ring_teeth << "}";
    else
      out << "sun_radius: " << JsonWriter::number(set.sun_radius)
          << ", ring_radius: " << JsonWriter::number(set.ring_radius);
    if (set.tooth_force_limit) out << ", tooth_force_limit: " << JsonWriter::number(*set.tooth_force_limit);
    out << "}\n";
  }
  out << "shift_elements:\n";
  for (const ShiftElement& e : gearbox.elements) {
    out << "  " << quoted(e.name) << ": {";
    if (e.kind == ElementKind::Clutch)
      out << "clutch: [" << body(gearbox, e.first) << ", " << body(gearbox, e.second) << "]";
    else
      out << "brake: " << body(gearbox, e.first);
    out << ", capacity: " << JsonWriter::number(e.capacity);
    if (e.actuator) {
      const ElementActuator& a = *e.actuator;
      out << ",\n      actuator: {piston_area: " << JsonWriter::number(a.piston_area)
          << ", friction_surfaces: " << a.friction_surfaces << ", mean_radius: " << JsonWriter::number(a.mean_radius)
          << ", return_spring_pressure: " << JsonWriter::number(a.return_spring_pressure)
          << ", max_pressure: " << JsonWriter::number(a.max_pressure)
          << ", time_constant: " << JsonWriter::number(a.time_constant)
          << ", fill_time: " << JsonWriter::number(a.fill_time) << ",\n        friction: {slip_rad_s: "
          << list(a.friction_slip) << ", mu: " << list(a.friction_mu) << "}}";
    }
    out << "}\n";
  }
  out << "gears:\n";
  for (const Gear& gear : gearbox.gears) {
    out << "  " << quoted(gear.name) << ": [";
    for (std::size_t i = 0; i < gear.engaged.size(); ++i)
      out << (i ? ", " : "") << quoted(gearbox.elements[gear.engaged[i]].name);
    out << "]\n";
  }
  return out.str();
}

}  // namespace atshift
