#include "atshift/formats/powertrain_loader.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "atshift/core/input_error.hpp"
#include "atshift/gearbox/gear_table.hpp"
#include "atshift/gearbox/gearbox_model.hpp"
#include "atshift/formats/gearbox_loader.hpp"
#include "atshift/formats/checked_values.hpp"
#include "atshift/io/yaml_reader.hpp"
#include "atshift/numerics/cubic_spline.hpp"
#include "atshift/powertrain/components/parameter_limits.hpp"

namespace atshift {
namespace {

constexpr const char* kFormat = "atshift-powertrain/1";


/// A list of exactly `count` entries, `what` describing them in the message.
std::vector<YamlNode> exactList(const YamlNode& node, std::size_t count, const std::string& what) {
  std::vector<YamlNode> items = node.elements();
  if (items.size() != count)
    node.fail("expected exactly " + std::to_string(count) + " entries " + what + ", got " +
              std::to_string(items.size()));
  return items;
}

void checkFormat(YamlMap& root) {
  const YamlNode node = root.required("format");
  const std::string format = node.asString();
  if (format == kFormat) return;
  const std::string base = "unsupported format '" + format + "': expected " + kFormat;
  if (format.rfind("atshift-gearbox/", 0) == 0)
    node.fail(base + " (this is a gearbox file; a powertrain file names its gearbox under 'gearbox')");
  if (format.rfind("atshift-powertrain/", 0) == 0) node.fail(base + " (a different version)");
  node.fail(base);
}

/// Resolves `gearbox:` relative to `base_dir` (the powertrain file's directory) and checks that
/// the file is there.
std::string resolveGearboxPath(const YamlNode& node, const std::string& base_dir) {
  const std::string written = node.asName();
  namespace fs = std::filesystem;
  fs::path resolved(written);
  if (resolved.is_relative()) resolved = fs::path(base_dir) / resolved;
  resolved = resolved.lexically_normal();
  std::error_code ec;
  const fs::file_status status = fs::status(resolved, ec);
  if (ec || !fs::exists(status))
    node.fail("gearbox file '" + written + "' not found (looked for '" + resolved.string() +
              "'; a relative path is taken relative to this powertrain file)");
  if (!fs::is_regular_file(status))
    node.fail("gearbox '" + written + "' ('" + resolved.string() + "') is not a regular file");
  return resolved.string();
}

EngineParameters readEngine(const YamlNode& section) {
  YamlMap map(section);
  EngineParameters p;
  {
    const YamlNode node = map.required("cylinders");
    p.cylinders = node.asInteger();
    if (p.cylinders < 1 || p.cylinders > limits::kMaxCylinders)
      node.fail("expected a whole number of cylinders from 1 to " +
                std::to_string(limits::kMaxCylinders) + ", got " + std::to_string(p.cylinders));
  }
  p.indicated_efficiency = readLimited(map, "indicated_efficiency", limits::kIndicatedEfficiency);
  p.heating_value = readLimited(map, "heating_value", limits::kHeatingValue);
  p.inertia = readLimited(map, "inertia", limits::kEngineInertia);
  {
    const YamlNode node = map.required("friction");
    const std::vector<YamlNode> items = exactList(node, 3, "[c_f1, c_f2, c_f3] (T_fr = c_f1*w^2 + c_f2*w + c_f3)");
    for (std::size_t i = 0; i < 3; ++i) {
      p.friction[i] = items[i].asFinite();
      const std::string why = checkLimit(p.friction[i], limits::kFrictionCoefficient);
      if (!why.empty()) items[i].fail(why);
    }
  }
  p.fuel_max = readLimited(map, "fuel_max", limits::kFuelMax);
  const YamlNode range = map.required("speed_range_rpm");
  {
    const std::vector<YamlNode> items = exactList(range, 2, "[lowest, highest] in rpm");
    double ends[2];
    for (std::size_t i = 0; i < 2; ++i) {
      ends[i] = items[i].asFinite();
      const std::string why = checkLimit(ends[i], limits::kEngineSpeedRpm);
      if (!why.empty()) items[i].fail(why);
    }
    if (!(ends[0] < ends[1]))
      range.fail("expected [lowest, highest] with lowest < highest, got [" + formatNumber(ends[0]) +
                 ", " + formatNumber(ends[1]) + "]");
    p.speed_min_rpm = ends[0];
    p.speed_max_rpm = ends[1];
  }
  {
    const YamlNode node = map.required("max_torque");
    const CubicSpline curve = readSplineTable(node, "rpm", "torque", &limits::kTableSpeedRpm,
                                                    &limits::kFullLoadTorque);
    if (curve.xMin() > p.speed_min_rpm || curve.xMax() < p.speed_max_rpm)
      node.fail("the full-load table spans " + formatNumber(curve.xMin()) + " to " +
                formatNumber(curve.xMax()) + " rpm but must cover the engine speed range " +
                formatNumber(p.speed_min_rpm) + " to " + formatNumber(p.speed_max_rpm) +
                " rpm (speed_range_rpm)");
    p.max_torque_rpm = curve.x();
    p.max_torque = curve.y();
  }
  map.finish({"cylinders", "indicated_efficiency", "heating_value", "inertia", "friction",
              "fuel_max", "speed_range_rpm", "max_torque"});
  return p;
}

TorqueConverterParameters readTorqueConverter(const YamlNode& section) {
  YamlMap map(section);
  TorqueConverterParameters p;
  p.pump_inertia = readLimited(map, "pump_inertia", limits::kPumpInertia);
  {
    const CubicSpline mp1000 = readSplineTable(map.required("mp1000"), "phi", "torque",
                                                     &limits::kSpeedRatio, &limits::kMp1000Torque);
    p.mp1000_phi = mp1000.x();
    p.mp1000_torque = mp1000.y();
  }
  {
    const CubicSpline xi = readSplineTable(map.required("torque_ratio"), "phi", "xi",
                                                 &limits::kSpeedRatio, &limits::kTorqueRatio);
    p.xi_phi = xi.x();
    p.xi = xi.y();
  }
  map.finish({"pump_inertia", "mp1000", "torque_ratio"});
  return p;
}

DrivelineParameters readDriveline(const YamlNode& section) {
  YamlMap map(section);
  DrivelineParameters p;
  p.final_drive = readLimited(map, "final_drive", limits::kFinalDrive);
  p.shaft_stiffness = readLimited(map, "shaft_stiffness", limits::kShaftStiffness);
  p.shaft_damping = readLimited(map, "shaft_damping", limits::kShaftDamping);
  YamlNode limit;
  if (map.optional("shaft_torque_limit", &limit)) {
    const double value = limit.asFinite();
    const std::string why = checkLimit(value, limits::kShaftTorqueLimit);
    if (!why.empty()) limit.fail(why);
    p.shaft_torque_limit = value;
    p.shaft_torque_limit_line = limit.line();
  }
  map.finish({"final_drive", "shaft_stiffness", "shaft_damping", "shaft_torque_limit"});
  return p;
}

VehicleParameters readVehicle(const YamlNode& section) {
  YamlMap map(section);
  VehicleParameters p;
  p.mass = readLimited(map, "mass", limits::kVehicleMass);
  p.wheel_radius = readLimited(map, "wheel_radius", limits::kWheelRadius);
  p.wheel_inertia = readLimited(map, "wheel_inertia", limits::kWheelInertia);
  p.frontal_area = readLimited(map, "frontal_area", limits::kFrontalArea);
  p.drag_coefficient = readLimited(map, "drag_coefficient", limits::kDragCoefficient);
  p.rolling_resistance = readLimited(map, "rolling_resistance", limits::kRollingResistance);
  p.air_density = readLimited(map, "air_density", limits::kAirDensity);
  p.gravity = readLimited(map, "gravity", limits::kGravity);
  map.finish({"mass", "wheel_radius", "wheel_inertia", "frontal_area", "drag_coefficient",
              "rolling_resistance", "air_density", "gravity"});
  return p;
}

/// A scenario as written, with the nodes of its gear names kept for the later gear checks.
struct ScenarioEntry {
  ShiftScenario scenario;
  YamlNode from_node, to_node;
};

std::vector<ScenarioEntry> readScenarios(const YamlNode& section) {
  std::vector<ScenarioEntry> out;
  for (const YamlNode& item : section.elements()) {
    YamlMap map(item);
    const YamlNode shift = map.required("shift");
    const std::vector<YamlNode> gears = exactList(shift, 2, "[from gear, to gear]");
    ShiftScenario s;
    s.from_gear = gears[0].asName();
    s.to_gear = gears[1].asName();
    if (s.from_gear == s.to_gear)
      gears[1].fail("a shift needs two different gears, got '" + s.from_gear + "' twice");
    s.speed_kmh = readLimited(map, "speed_kmh", limits::kScenarioSpeedKmh);
    if (map.has("grade_percent")) s.grade_percent = readLimited(map, "grade_percent", limits::kGradePercent);
    if (map.has("pedal")) s.pedal = readLimited(map, "pedal", limits::kPedal);
    s.line = item.line();
    map.finish({"shift", "speed_kmh", "grade_percent", "pedal"});
    out.push_back(ScenarioEntry{s, gears[0], gears[1]});
  }
  return out;
}

std::string gearList(const Gearbox& gearbox) {
  std::string list;
  for (const Gear& gear : gearbox.gears) list += (list.empty() ? "" : ", ") + gear.name;
  return list;
}

std::string ratioText(const GearTable& table, int gear) {
  return formatNumber(table.gears[static_cast<std::size_t>(gear)].kinematics.ratio);
}

/// Names exist, both gears are forward gears, and [from, to] is a direct shift of the gear
/// table (any ordered pair that swaps elements in one inertia phase: up or down, adjacent or
/// skip). Each failure says which of these it is.
void checkScenarioGears(const Gearbox& gearbox, const GearTable& table,
                        const std::string& gearbox_file, ScenarioEntry* entry) {
  ShiftScenario& s = entry->scenario;
  s.from_index = gearbox.findGear(s.from_gear);
  if (s.from_index < 0)
    entry->from_node.fail("unknown gear '" + s.from_gear + "': gearbox '" + gearbox_file +
                          "' has gears " + gearList(gearbox));
  s.to_index = gearbox.findGear(s.to_gear);
  if (s.to_index < 0)
    entry->to_node.fail("unknown gear '" + s.to_gear + "': gearbox '" + gearbox_file +
                        "' has gears " + gearList(gearbox));
  if (table.findShift(gearbox, s.from_gear, s.to_gear)) return;
  const std::string shift = "[" + s.from_gear + ", " + s.to_gear + "] is not a shift: ";
  const auto& gears = table.gears;
  if (!gears[static_cast<std::size_t>(s.from_index)].forward())
    entry->from_node.fail(shift + "gear '" + s.from_gear + "' is a reverse gear (ratio " +
                          ratioText(table, s.from_index) + ")");
  if (!gears[static_cast<std::size_t>(s.to_index)].forward())
    entry->to_node.fail(shift + "gear '" + s.to_gear + "' is a reverse gear (ratio " +
                        ratioText(table, s.to_index) + ")");
  entry->to_node.fail(shift + table.whyNotAShift(gearbox, s.from_gear, s.to_gear) + " (atshift check lists the direct shifts of '" +
                      gearbox_file + "')");
}

/// Model constructors re-validate what the loader has checked with lines; if one still
/// objects, say so at the section rather than escape as a non-InputError.
template <class Model, class Parameters>
Model build(const YamlNode& section, Parameters parameters) {
  try {
    return Model(std::move(parameters));
  } catch (const std::invalid_argument& e) {
    section.fail(e.what());
  }
}

Powertrain parsePowertrainNode(const YamlNode& root_node, const std::string& base_dir) {
  const std::string& path = root_node.file();
  YamlMap root(root_node);
  checkFormat(root);
  const std::string name = root.required("name").asString();
  const YamlNode gearbox_node = root.required("gearbox");
  const std::string gearbox_file = resolveGearboxPath(gearbox_node, base_dir);
  const YamlNode engine_node = root.required("engine");
  const YamlNode converter_node = root.required("torque_converter");
  const YamlNode driveline_node = root.required("driveline");
  const YamlNode vehicle_node = root.required("vehicle");
  const YamlNode scenarios_node = root.required("scenarios");
  root.finish({"format", "name", "gearbox", "engine", "torque_converter", "driveline", "vehicle",
               "scenarios"});

  EngineModel engine = build<EngineModel>(engine_node, readEngine(engine_node));
  TorqueConverterModel converter =
      build<TorqueConverterModel>(converter_node, readTorqueConverter(converter_node));
  DrivelineModel driveline = build<DrivelineModel>(driveline_node, readDriveline(driveline_node));
  VehicleModel vehicle = build<VehicleModel>(vehicle_node, readVehicle(vehicle_node));
  std::vector<ScenarioEntry> entries = readScenarios(scenarios_node);

  // The powertrain's own content is valid; now the gearbox it names (its errors name it).
  std::shared_ptr<const GearboxModel> gearbox = GearboxModel::make(loadGearbox(gearbox_file));
  std::vector<ShiftScenario> scenarios;
  for (ScenarioEntry& entry : entries) {
    checkScenarioGears(gearbox->gearbox(), gearbox->gearTable(), gearbox_node.asName(), &entry);
    scenarios.push_back(entry.scenario);
  }

  return Powertrain{name,
                    path,
                    gearbox_file,
                    std::move(gearbox),
                    std::move(engine),
                    std::move(converter),
                    std::move(driveline),
                    std::move(vehicle),
                    std::move(scenarios)};
}

}  // namespace

Powertrain loadPowertrain(const std::string& path) {
  return parsePowertrainNode(YamlNode::loadFile(path), std::filesystem::path(path).parent_path().string());
}

Powertrain parsePowertrain(const std::string& yaml_text, const std::string& file_label, const std::string& base_dir) {
  return parsePowertrainNode(YamlNode::parse(yaml_text, file_label), base_dir);
}

}  // namespace atshift
