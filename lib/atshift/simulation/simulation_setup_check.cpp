#include "atshift/simulation/simulation_setup_check.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "atshift/core/format_number.hpp"
#include "atshift/numerics/units.hpp"

namespace atshift {
void checkSimulationSetup(const Powertrain& powertrain, const SimulationSetup& setup, const ControlHistory& controls,
                const SimulationOptions& options) {
  const int E = powertrain.gearbox().numElements();
  std::vector<int> role(E, 0);  // 1 locked, 2 slipping
  auto fail = [](const std::string& what) { throw std::invalid_argument("simulate: " + what); };
  for (int e : setup.locked) {
    if (e < 0 || e >= E || role[e] != 0) fail("locked elements must be distinct shift elements");
    role[e] = 1;
  }
  for (int e : setup.slipping) {
    if (e < 0 || e >= E || role[e] != 0) fail("slipping elements must be distinct shift elements, none of them locked");
    role[e] = 2;
  }
  for (int e : setup.lock_on_sync)
    if (e < 0 || e >= E || role[e] != 2) fail("lock_on_sync elements must be slipping elements");
  std::vector<char> engaged(E, 0);
  for (const SyncEngagement& engagement : setup.engage_at_sync) {
    const int e = engagement.element;
    const bool on_sync =
        std::find(setup.lock_on_sync.begin(), setup.lock_on_sync.end(), e) != setup.lock_on_sync.end();
    const std::string name = e >= 0 && e < E ? "'" + powertrain.gearbox().elements[e].name + "'" : std::to_string(e);
    if (!on_sync || engaged[e] || controls.columnOf(e) < 0)
      fail("engage_at_sync element " + name + ": engage_at_sync elements must be distinct lock_on_sync elements with a history column");
    if (!std::isfinite(engagement.torque)) fail("engage_at_sync element " + name + ": its engagement torque must be finite");
    engaged[e] = 1;
  }
  if (setup.body_speeds.size() != powertrain.gearbox().numBodies()) fail("body_speeds must hold every body");
  if (!(setup.engine_speed <= powertrain.engine.speedMax() * (1.0 + 1e-9)))
    fail("the start's engine speed " + formatMessage("%.9g", setup.engine_speed * kRadPerSecondToRpm) +
         " rpm is above the engine's speed limit " + formatMessage("%.9g", powertrain.engine.speedMax() * kRadPerSecondToRpm) + " rpm");
  if (controls.times.empty() || controls.values.rows() != static_cast<int>(controls.times.size()) ||
      controls.values.cols() != controls.columns())
    fail("the control history's values must have one row per time and one column per control");
  if (!controls.pressure_commands) return;
  const Gearbox& box = powertrain.gearbox();
  if (options.friction != FrictionLaw::Coulomb)
    fail("pressure commands need the Coulomb friction law (a friction torque is the actuator's capacity)");
  if (!setup.engage_at_sync.empty())
    fail("pressure commands have no sync-triggered engagement (its torque would be read as a pressure)");
  if (setup.pressures.size() != E) fail("pressure control: pressures must hold every element");
  if (!setup.fill_until.empty() && static_cast<int>(setup.fill_until.size()) != E)
    fail("pressure control: fill_until must be empty or hold every element");
  for (int e = 0; e < E; ++e) {
    const ShiftElement& element = box.elements[e];
    if (!setup.fill_until.empty() && !(setup.fill_until[e] >= 0.0 && std::isfinite(setup.fill_until[e])))
      fail("pressure control: the fill of " + element.name + " must end at a finite time >= 0");
    if (controls.columnOf(e) < 0) continue;
    if (!element.actuator) fail("pressure control: shift element " + element.name + " has a command but no actuator");
    const double p_max = element.actuator->max_pressure / kPascalPerBar;
    if (!(setup.pressures[e] >= 0.0 && setup.pressures[e] <= p_max * (1.0 + 1e-9)))
      fail("pressure control: the initial pressure of " + element.name + " must be within [0, " + formatMessage("%.9g", p_max) +
           "] bar");
  }
}

}  // namespace atshift
