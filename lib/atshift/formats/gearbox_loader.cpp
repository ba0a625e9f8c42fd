#include "atshift/formats/gearbox_loader.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "atshift/core/format_number.hpp"
#include "atshift/core/input_error.hpp"
#include "atshift/formats/checked_values.hpp"
#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/io/yaml_reader.hpp"
#include "atshift/powertrain/components/clutch_actuator.hpp"
#include "atshift/powertrain/components/parameter_limits.hpp"

namespace atshift {
namespace {

constexpr const char* kFormat = "atshift-gearbox/1";
// Bounds that catch unit mistakes and pasted garbage (a 1e30 inertia) without limiting any
// real transmission: the heaviest mining-truck drums are a few kg·m², planetary radii are
// centimetres, shift-element capacities tens of kN·m.
constexpr double kMaxInertia = 1.0e4;    // kg·m²
constexpr double kMaxRadius = 10.0;      // m
// Lower bounds of the same kind: a 1 g gear of 5 mm radius has 1e-8 kg·m², no pitch radius is
// below 0.1 mm. Smaller is a unit slip or a stray exponent, and a denormal inertia overflows
// 1/J in the reduced KKT matrices (a fuzz finding: `0.1e-320` loaded, then no locked set factorised).
constexpr double kMinInertia = 1.0e-8;   // kg·m²
constexpr double kMinRadius = 1.0e-4;    // m
constexpr double kMaxCapacity = 1.0e7;   // N·m
constexpr long kMinTeeth = 3, kMaxTeeth = 10000;

// Names of bodies, sets, elements and gears are identifiers: they appear on command lines
// (--gear, --shift 1-2), in CSV headers and in written gearbox files. Control characters
// make no sense there (a NUL ends a C string), and a name beyond YAML's 1024-character limit
// on implicit keys would make the written file unreadable (a fuzz finding: a gear name of
// NUL bytes, each written as \u0000).
constexpr std::size_t kMaxNameLength = 128;

/// Checks the name of entry `name` of the user-named map `section` ("bodies", "gears", ...).
void checkName(const std::string& name, const YamlNode& value, const std::string& section) {
  // Say where without echoing the name itself: it may hold the characters that are the problem.
  const YamlNode where(value.raw(), std::make_shared<const std::string>(value.file()), section);
  if (name.empty()) where.fail("expected a non-empty name");
  if (name.size() > kMaxNameLength)
    where.fail("a name of " + std::to_string(name.size()) + " characters: expected at most " +
               std::to_string(kMaxNameLength));
  for (unsigned char c : name)
    if (c < 0x20 || c == 0x7f)
      where.fail("a name holds the control character " + std::to_string(c) + ": expected printable characters");
}

/// A body name, or kHousing for "housing" where that is allowed.
int resolveBody(const Gearbox& gearbox, const YamlNode& node, bool housing_allowed) {
  const std::string name = node.asName();
  if (name == "housing") {
    if (!housing_allowed) node.fail("'housing' is not a body here: expected the name of a body");
    return kHousing;
  }
  const int index = gearbox.findBody(name);
  if (index < 0) node.fail("unknown body '" + name + "': expected one of the names under 'bodies'");
  return index;
}

void readBodies(YamlMap& root, Gearbox& gearbox) {
  YamlNode bodies_node = root.required("bodies");
  YamlMap bodies(bodies_node);
  auto entries = bodies.entries();
  if (entries.empty()) bodies_node.fail("expected at least one body");
  for (auto& [name, value] : entries) {
    checkName(name, value, "bodies");
    if (name == "housing") value.fail("'housing' is reserved for the casing: choose another body name");
    const double inertia = value.asPositive();
    if (inertia > kMaxInertia)
      value.fail("inertia " + value.raw().Scalar() + " kg·m² is absurd: expected at most " +
                 std::to_string(static_cast<long>(kMaxInertia)) + " kg·m²");
    if (inertia < kMinInertia)
      value.fail("inertia " + value.raw().Scalar() + " kg·m² is absurd: expected at least 1e-8 kg·m²");
    gearbox.bodies.push_back(Body{name, inertia, value.line()});
  }
}

void readGearsetSize(YamlMap& set, const YamlNode& node, Gearset& gearset) {
  YamlNode sun_radius, ring_radius, teeth;
  const bool has_sun = set.optional("sun_radius", &sun_radius);
  const bool has_ring = set.optional("ring_radius", &ring_radius);
  const bool has_teeth = set.optional("teeth", &teeth);
  if (has_teeth && (has_sun || has_ring))
    node.fail("give either sun_radius and ring_radius or teeth, not both");
  if (has_teeth) {
    YamlMap teeth_map(teeth);
    const YamlNode sun = teeth_map.required("sun");
    const YamlNode ring = teeth_map.required("ring");
    teeth_map.finish({"sun", "ring"});
    for (const YamlNode* count : {&sun, &ring}) {
      const long value = count->asInteger();
      if (value < kMinTeeth || value > kMaxTeeth)
        count->fail("expected a tooth count between " + std::to_string(kMinTeeth) + " and " +
                    std::to_string(kMaxTeeth) + ", got " + std::to_string(value));
    }
    gearset.given_as_teeth = true;
    gearset.sun_teeth = sun.asInteger();
    gearset.ring_teeth = ring.asInteger();
    gearset.ring_radius = 1.0;
    gearset.sun_radius = static_cast<double>(gearset.sun_teeth) / static_cast<double>(gearset.ring_teeth);
  } else {
    if (!has_sun || !has_ring)
      node.fail("expected sun_radius and ring_radius, or teeth: {sun: N, ring: N}");
    for (const YamlNode* radius : {&sun_radius, &ring_radius}) {
      const double value = radius->asPositive();
      if (value > kMaxRadius)
        radius->fail("radius " + radius->raw().Scalar() + " m is absurd: expected at most 10 m");
      if (value < kMinRadius)
        radius->fail("radius " + radius->raw().Scalar() + " m is absurd: expected at least 1e-4 m");
    }
    gearset.sun_radius = sun_radius.asPositive();
    gearset.ring_radius = ring_radius.asPositive();
  }
  if (gearset.sun_radius >= gearset.ring_radius)
    node.fail(std::string("sun must be smaller than ring in a ") +
              (gearset.type == GearsetType::DoublePinion ? "double-pinion" : "simple") +
              " set (alpha = sun/ring = " + std::to_string(gearset.alpha()) + ", expected < 1)");
}

void readGearsets(YamlMap& root, Gearbox& gearbox) {
  YamlNode sets_node = root.required("gearsets");
  YamlMap sets(sets_node);
  auto entries = sets.entries();
  if (entries.empty()) sets_node.fail("expected at least one gearset");
  for (auto& [name, value] : entries) {
    checkName(name, value, "gearsets");
    YamlMap set(value);
    Gearset gearset;
    gearset.name = name;
    gearset.line = value.line();
    YamlNode type;
    if (set.optional("type", &type)) {
      const std::string text = type.asString();
      if (text == "simple") gearset.type = GearsetType::Simple;
      else if (text == "double_pinion") gearset.type = GearsetType::DoublePinion;
      else type.fail("unknown gearset type '" + text + "': expected simple or double_pinion");
    }
    const YamlNode sun = set.required("sun");
    const YamlNode ring = set.required("ring");
    const YamlNode carrier = set.required("carrier");
    gearset.sun = resolveBody(gearbox, sun, true);
    gearset.ring = resolveBody(gearbox, ring, true);
    gearset.carrier = resolveBody(gearbox, carrier, true);
    const int members[3] = {gearset.sun, gearset.ring, gearset.carrier};
    const YamlNode* member_nodes[3] = {&sun, &ring, &carrier};
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < a; ++b)
        if (members[a] == members[b])
          member_nodes[a]->fail(members[a] == kHousing
                                    ? "two members of one set on the housing would hold the whole set: expected at most one"
                                    : "body '" + gearbox.bodies[members[a]].name +
                                          "' is used twice in one gearset: expected three different members");
    readGearsetSize(set, value, gearset);
    YamlNode limit;
    if (set.optional("tooth_force_limit", &limit)) {
      // In the unit of the set's tooth force: N with radii, N·m of ring mesh torque with teeth (§2.3).
      const double value_read = limit.asFinite();
      const std::string why = checkLimit(value_read, limits::kToothForceLimit);
      if (!why.empty()) limit.fail(why + (gearset.given_as_teeth ? " (N*m of ring mesh torque: the set is given by teeth)" : " (N)"));
      gearset.tooth_force_limit = value_read;
      gearset.tooth_force_limit_line = limit.line();
    }
    set.finish({"type", "sun", "ring", "carrier", "sun_radius", "ring_radius", "teeth", "tooth_force_limit"});
    gearbox.gearsets.push_back(gearset);
  }
}

/// The `actuator:` mapping of a shift element (docs/formats.md §2.4): every value within its range
/// (parameter_limits.hpp), then the checks across values of checkActuatorConsistency, each
/// reported at the line of its key.
ElementActuator readActuator(const YamlNode& node) {
  YamlMap map(node);
  ElementActuator a;
  a.piston_area = readLimited(map, "piston_area", limits::kPistonArea);
  const YamlNode surfaces = map.required("friction_surfaces");
  a.friction_surfaces = surfaces.asInteger();
  const std::string surfaces_problem = limits::frictionSurfacesProblem(a.friction_surfaces);
  if (!surfaces_problem.empty()) surfaces.fail(surfaces_problem);
  a.mean_radius = readLimited(map, "mean_radius", limits::kMeanRadius);
  a.return_spring_pressure = readLimited(map, "return_spring_pressure", limits::kReturnSpringPressure);
  a.max_pressure = readLimited(map, "max_pressure", limits::kMaxPressure);
  a.time_constant = readLimited(map, "time_constant", limits::kPressureTimeConstant);
  a.fill_time = readLimited(map, "fill_time", limits::kFillTime);
  const YamlNode friction = map.required("friction");
  const CubicSpline mu = readSplineTable(friction, "slip_rad_s", "mu", &limits::kSlipSpeed,
                                         &limits::kClutchFrictionCoefficient);
  a.friction_slip = mu.x();
  a.friction_mu = mu.y();
  map.finish({"piston_area", "friction_surfaces", "mean_radius", "return_spring_pressure", "max_pressure",
              "time_constant", "fill_time", "friction"});
  std::string key;
  const std::string why = checkActuatorConsistency(a, &key);
  if (!why.empty()) {
    if (key == "max_pressure") map.required("max_pressure").fail(why);
    YamlMap(friction).required("slip_rad_s").fail(why);
  }
  return a;
}

/// An actuated element's capacity is C(p_max, 0). Where the file gives `capacity` as well, the two
/// sources of one number must agree within 1 %.
constexpr double kCapacityAgreement = 0.01;

void readShiftElements(YamlMap& root, Gearbox& gearbox) {
  YamlNode elements_node = root.required("shift_elements");
  YamlMap elements(elements_node);
  for (auto& [name, value] : elements.entries()) {
    checkName(name, value, "shift_elements");
    YamlMap spec(value);
    ShiftElement element;
    element.name = name;
    element.line = value.line();
    YamlNode clutch, brake;
    const bool is_clutch = spec.optional("clutch", &clutch);
    const bool is_brake = spec.optional("brake", &brake);
    if (is_clutch == is_brake)
      value.fail("expected exactly one of 'clutch: [body, body]' or 'brake: body'");
    if (is_clutch) {
      element.kind = ElementKind::Clutch;
      const std::vector<YamlNode> ends = clutch.elements();
      if (ends.size() != 2) clutch.fail("a clutch joins exactly two bodies: expected [body, body]");
      element.first = resolveBody(gearbox, ends[0], false);
      element.second = resolveBody(gearbox, ends[1], false);
      if (element.first == element.second)
        clutch.fail("a clutch must join two different bodies");
    } else {
      element.kind = ElementKind::Brake;
      element.first = resolveBody(gearbox, brake, false);
      element.second = kHousing;
    }
    YamlNode actuator;
    if (spec.optional("actuator", &actuator)) element.actuator = readActuator(actuator);
    YamlNode capacity;
    bool has_capacity = true;
    if (element.actuator)
      has_capacity = spec.optional("capacity", &capacity);
    else
      capacity = spec.required("capacity");
    if (has_capacity) {
      element.capacity = capacity.asPositive();
      if (element.capacity > kMaxCapacity)
        capacity.fail("capacity " + capacity.raw().Scalar() + " N·m is absurd: expected at most 1e7 N·m");
    }
    if (element.actuator) {
      const double from_actuator = element.actuator->staticCapacityAtMaxPressure();
      if (has_capacity && std::abs(element.capacity - from_actuator) > kCapacityAgreement * from_actuator)
        capacity.fail("capacity " + capacity.raw().Scalar() + " N·m disagrees with its actuator's C(p_max, 0) = mu(0)·n·r_m·A·(p_max - p_ret) = " +
                      formatNumber(from_actuator) + " N·m: expected agreement within 1 % (or leave capacity out)");
      if (!has_capacity) {
        if (from_actuator > kMaxCapacity)
          actuator.fail("its C(p_max, 0) of " + formatNumber(from_actuator) + " N·m is absurd: expected at most 1e7 N·m");
        element.capacity = from_actuator;
      }
    }
    spec.finish({"clutch", "brake", "capacity", "actuator"});
    gearbox.elements.push_back(element);
  }
}

void readGears(YamlMap& root, Gearbox& gearbox) {
  YamlNode gears_node = root.required("gears");
  YamlMap gears(gears_node);
  auto entries = gears.entries();
  if (entries.empty()) gears_node.fail("expected at least one gear");
  for (auto& [name, value] : entries) {
    checkName(name, value, "gears");
    Gear gear;
    gear.name = name;
    gear.line = value.line();
    for (const YamlNode& item : value.elements()) {
      const std::string element_name = item.asName();
      const int index = gearbox.findElement(element_name);
      if (index < 0)
        item.fail("unknown shift element '" + element_name +
                  "': expected one of the names under 'shift_elements'");
      for (int seen : gear.engaged)
        if (seen == index) item.fail("shift element '" + element_name + "' is listed twice in this gear");
      gear.engaged.push_back(index);
    }
    gearbox.gears.push_back(gear);
  }
}

void validateGears(const Gearbox& gearbox) {
  for (const Gear& gear : gearbox.gears) {
    try {
      gearKinematics(gearbox, gear.engaged);
    } catch (const std::invalid_argument& e) {
      throw InputError(gearbox.source_file, gear.line, "gears." + gear.name, e.what());
    }
  }
}

}  // namespace

static Gearbox parseGearboxNode(const YamlNode& document) {
  Gearbox gearbox;
  gearbox.source_file = document.file();
  YamlMap root(document);
  const YamlNode format = root.required("format");
  if (format.asString() != kFormat)
    format.fail("unsupported format '" + format.asString() + "': expected " + kFormat);
  gearbox.name = root.required("name").asString();
  readBodies(root, gearbox);
  const YamlNode input = root.required("input");
  const YamlNode output = root.required("output");
  gearbox.input = resolveBody(gearbox, input, false);
  gearbox.output = resolveBody(gearbox, output, false);
  if (gearbox.input == gearbox.output) output.fail("output must be a different body from input");
  readGearsets(root, gearbox);
  readShiftElements(root, gearbox);
  readGears(root, gearbox);
  root.finish({"format", "name", "input", "output", "bodies", "gearsets", "shift_elements", "gears"});
  validateGears(gearbox);
  return gearbox;
}

Gearbox loadGearbox(const std::string& path) { return parseGearboxNode(YamlNode::loadFile(path)); }

Gearbox parseGearbox(const std::string& yaml_text, const std::string& file_label) {
  return parseGearboxNode(YamlNode::parse(yaml_text, file_label));
}

}  // namespace atshift
