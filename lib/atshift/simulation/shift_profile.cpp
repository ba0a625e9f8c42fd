#include "atshift/simulation/shift_profile.hpp"

#include <cmath>

#include "atshift/core/domain_error.hpp"

namespace atshift {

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
      const ShiftElement& element = gearbox.elements[shift.on_coming[k]];
      const double magnitude = options.oncoming_torque > 0.0 ? options.oncoming_torque : 0.5 * element.capacity;
      check(magnitude <= element.capacity, "--oncoming-torque",
            "expected at most the capacity of " + element.name + " (" + std::to_string(element.capacity) + " N·m)");
      const double sign = element.slip(start.body_speeds) > 0.0 ? -1.0 : 1.0;  // oppose the slip
      history.values(r, 1 + static_cast<int>(shift.off_going.size() + k)) = applied * sign * magnitude;
    }
  }
  return history;
}

}  // namespace atshift
