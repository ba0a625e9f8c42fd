#include "atshift/simulation/shift_profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "atshift/core/domain_error.hpp"
#include "atshift/numerics/units.hpp"
#include "atshift/powertrain/components/clutch_actuator.hpp"

namespace atshift {
namespace {

/// The on-coming torque of element e with the profile's options, signed to oppose its slip at
/// the start; DomainError naming --oncoming-torque above the element's capacity.
double oncomingTorque(const Gearbox& gearbox, int e, const OperatingPoint& start, const ShiftProfileOptions& options) {
  const ShiftElement& element = gearbox.elements[e];
  const double magnitude = options.oncoming_torque > 0.0 ? options.oncoming_torque : 0.5 * element.capacity;
  if (!(magnitude <= element.capacity))
    throw DomainError("ShiftProfileOptions::--oncoming-torque",
                      "expected at most the capacity of " + element.name + " (" + std::to_string(element.capacity) + " N·m)");
  const double sign = element.slip(start.body_speeds) > 0.0 ? -1.0 : 1.0;  // oppose the slip
  return sign * magnitude;
}

}  // namespace

const char* toString(ShiftProfileKind kind) {
  switch (kind) {
    case ShiftProfileKind::Upshift: return "upshift";
    case ShiftProfileKind::DownshiftFlare: return "downshift-flare";
    case ShiftProfileKind::DownshiftPullUp: return "downshift-pull-up";
  }
  return "?";
}

ShiftProfileKind shiftProfileKind(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                                  const ShiftProfileOptions& options) {
  if (shift.upshift()) return ShiftProfileKind::Upshift;
  // Power on: the engine keeps its fuel and drives the turbine, so that the input, once the
  // off-going element lets go, runs up by itself; and it can run up to the target: the
  // engine, which turns at least as fast as the turbine while it drives it, still has a
  // positive net torque at the target gear's input speed.
  const double target_input =
      powertrain.gearTable().gears[shift.to].kinematics.ratio * start.body_speeds[powertrain.gearbox().output];
  const bool power_on = !options.cut_fuel && start.fuel > 0.0 && start.turbine_torque > 0.0 &&
                        powertrain.engine.indicatedTorque(start.fuel) > powertrain.engine.frictionTorque(target_input).value;
  // A single swap: with the held elements locked and the swapped ones open, only the input and
  // the output turn freely, so the input's speed alone closes the on-coming slip. With more
  // swapped elements the open gearbox has internal degrees of freedom that nothing steers.
  const bool single_swap = shift.degrees_of_freedom == 2;
  return power_on && single_swap ? ShiftProfileKind::DownshiftFlare : ShiftProfileKind::DownshiftPullUp;
}

SimulationSetup shiftSetup(const Shift& shift, const OperatingPoint& start) {
  SimulationSetup setup;
  setup.locked = shift.locked;
  setup.slipping = shift.off_going;
  setup.slipping.insert(setup.slipping.end(), shift.on_coming.begin(), shift.on_coming.end());
  setup.lock_on_sync = shift.on_coming;
  setup.engine_speed = start.engine_speed;
  setup.body_speeds = start.body_speeds;
  setup.torsion = start.torsion;
  setup.wheel_speed = start.wheel_speed;
  return setup;
}

SimulationSetup pressureControlSetup(const Gearbox& gearbox, const Shift& shift, const OperatingPoint& start) {
  SimulationSetup setup = shiftSetup(shift, start);
  const int E = gearbox.numElements();
  setup.pressures = Eigen::VectorXd::Zero(E);
  setup.fill_until.assign(static_cast<std::size_t>(E), 0.0);
  double fill = 0.0;
  for (int e : setup.slipping) {
    const ShiftElement& element = gearbox.elements[e];
    if (!element.actuator)
      throw std::invalid_argument("shift element " + element.name + " has no actuator, so it takes no pressure command");
    const bool on_coming = std::find(shift.on_coming.begin(), shift.on_coming.end(), e) != shift.on_coming.end();
    if (on_coming) fill = std::max(fill, element.actuator->fill_time);
    else setup.pressures[e] = element.actuator->max_pressure / kPascalPerBar;
  }
  for (int e : shift.on_coming) setup.fill_until[static_cast<std::size_t>(e)] = fill;
  return setup;
}

ControlHistory shiftProfile(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                            const ShiftProfileOptions& options) {
  const Gearbox& gearbox = powertrain.gearbox();
  auto check = [](bool ok, const char* field, const std::string& expected) {
    if (!ok) throw DomainError(std::string("ShiftProfileOptions::") + field, expected);
  };
  check(std::isfinite(options.release_at) && options.release_at >= 0.0, "release_at", "expected a time >= 0 s");
  check(std::isfinite(options.release_time) && options.release_time > 0.0, "release_time", "expected a time > 0 s");
  check(std::isfinite(options.ramp_time) && options.ramp_time > 0.0, "ramp_time", "expected a time > 0 s");
  check(std::isfinite(options.oncoming_torque) && options.oncoming_torque >= 0.0, "oncoming_torque",
        "expected a torque magnitude >= 0 N·m");

  ControlHistory history;
  history.elements = shift.off_going;
  history.elements.insert(history.elements.end(), shift.on_coming.begin(), shift.on_coming.end());
  const double t0 = options.release_at;
  history.times = {0.0};
  if (t0 > 0.0) history.times.push_back(t0);
  const double t_release = t0 + options.release_time, t_ramp = t0 + options.ramp_time;
  history.times.push_back(std::min(t_release, t_ramp));
  if (t_release != t_ramp) history.times.push_back(std::max(t_release, t_ramp));
  const int rows = static_cast<int>(history.times.size());
  // downshift-flare: the on-coming elements stay open until the sync (builtInShift engages them there).
  const bool open_oncoming = shiftProfileKind(powertrain, shift, start, options) == ShiftProfileKind::DownshiftFlare;
  history.values = Eigen::MatrixXd::Zero(rows, history.columns());
  const std::vector<int>& engaged = gearbox.gears[shift.from].engaged;
  for (int r = 0; r < rows; ++r) {
    const double t = history.times[r];
    history.values(r, 0) = options.cut_fuel && t >= t0 ? 0.0 : start.fuel;
    const double released = std::min(1.0, std::max(0.0, (t - t0) / options.release_time));
    const double applied = std::min(1.0, std::max(0.0, (t - t0) / options.ramp_time));
    for (std::size_t k = 0; k < shift.off_going.size(); ++k) {
      const int e = shift.off_going[k];
      int slot = 0;
      while (engaged[slot] != e) ++slot;
      history.values(r, 1 + static_cast<int>(k)) = (1.0 - released) * start.reaction_torques[slot];
    }
    for (std::size_t k = 0; k < shift.on_coming.size(); ++k) {
      const double torque = oncomingTorque(gearbox, shift.on_coming[k], start, options);
      history.values(r, 1 + static_cast<int>(shift.off_going.size() + k)) = open_oncoming ? 0.0 : applied * torque;
    }
  }
  return history;
}

BuiltInShift builtInShift(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                          const ShiftProfileOptions& options) {
  BuiltInShift built;
  built.kind = shiftProfileKind(powertrain, shift, start, options);
  built.history = shiftProfile(powertrain, shift, start, options);
  built.setup = shiftSetup(shift, start);
  if (built.kind == ShiftProfileKind::DownshiftFlare)
    for (int e : shift.on_coming) built.setup.engage_at_sync.push_back({e, oncomingTorque(powertrain.gearbox(), e, start, options)});
  return built;
}

BuiltInShift builtInPressureShift(const Powertrain& powertrain, const Shift& shift, const OperatingPoint& start,
                                  const ShiftProfileOptions& options) {
  BuiltInShift built;
  built.kind = shiftProfileKind(powertrain, shift, start, options);
  if (built.kind == ShiftProfileKind::DownshiftFlare)
    throw DomainError("the built-in downshift-flare profile",
                      "it engages the on-coming element at synchronisation, which pressure commands cannot express: "
                      "give a history of pressure commands (--controls), or torque control (--actuators ideal)");
  // The torque profile's checks of the options, and its fuel column.
  const ControlHistory torques = shiftProfile(powertrain, shift, start, options);
  built.setup = pressureControlSetup(powertrain.gearbox(), shift, start);
  const Gearbox& gearbox = powertrain.gearbox();
  double fill = 0.0;
  for (double end : built.setup.fill_until) fill = std::max(fill, end);
  const double release = fill + options.release_at, released = release + options.release_time,
               applied = fill + options.ramp_time;
  ControlHistory& history = built.history;
  history.elements = torques.elements;
  history.pressure_commands = true;
  history.times = {0.0, fill, release, released, applied};
  std::sort(history.times.begin(), history.times.end());
  history.times.erase(std::unique(history.times.begin(), history.times.end()), history.times.end());
  const int rows = static_cast<int>(history.times.size());
  history.values = Eigen::MatrixXd::Zero(rows, history.columns());
  const auto ramp = [](double t, double from, double length) { return std::clamp((t - from) / length, 0.0, 1.0); };
  for (int r = 0; r < rows; ++r) {
    const double t = history.times[static_cast<std::size_t>(r)];
    history.values(r, 0) = options.cut_fuel && t >= release ? 0.0 : start.fuel;
    for (std::size_t k = 0; k < history.elements.size(); ++k) {
      const int e = history.elements[k];
      const ClutchActuatorModel actuator(*gearbox.elements[e].actuator, "shift_elements." + gearbox.elements[e].name + ".actuator");
      const double p_max = actuator.maxPressure() / kPascalPerBar;
      double command;
      if (k < shift.off_going.size()) {
        command = (1.0 - ramp(t, release, options.release_time)) * p_max;
      } else {
        const double kiss = actuator.returnSpringPressure() / kPascalPerBar;
        const double torque = std::abs(oncomingTorque(gearbox, e, start, options));
        const double target = torque > 0.0 ? std::min(p_max, actuator.pressureForStaticCapacity(torque) / kPascalPerBar) : kiss;
        command = kiss + ramp(t, fill, options.ramp_time) * (target - kiss);
      }
      history.values(r, 1 + static_cast<int>(k)) = command;
    }
  }
  return built;
}

}  // namespace atshift
