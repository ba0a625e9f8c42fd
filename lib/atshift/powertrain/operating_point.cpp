#include "atshift/powertrain/operating_point.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "atshift/core/format_number.hpp"
#include "atshift/powertrain/components/parameter_limits.hpp"
#include "atshift/gearbox/gear_kinematics.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"
#include "atshift/numerics/first_root.hpp"
#include "atshift/numerics/units.hpp"

namespace atshift {

std::string pointLabel(const Gearbox& gearbox, int gear, double speed_kmh, double grade_percent) {
  return "gear " + gearbox.gears[gear].name + formatMessage(" at %g km/h", speed_kmh) +
         (grade_percent != 0.0 ? formatMessage(" on a %g %% grade", grade_percent) : "");
}

std::string pointRequestProblem(double speed_kmh, double grade_percent) {
  if (!(std::isfinite(speed_kmh) && speed_kmh > 0.0 && speed_kmh <= 500.0))
    return formatMessage("vehicle speed %g km/h, expected in (0, 500]", speed_kmh);
  return checkLimit(grade_percent, limits::kGradePercent);
}

EngineSpeedWindow engineSpeedWindow(const Powertrain& powertrain, double turbine_speed) {
  const TorqueConverterModel& tc = powertrain.torque_converter;
  EngineSpeedWindow window{powertrain.engine.speedMin(), powertrain.engine.speedMax()};
  if (tc.phiMax() > 0.0) window.lo = std::max(window.lo, turbine_speed / tc.phiMax());
  if (tc.phiMin() > 0.0) window.hi = std::min(window.hi, turbine_speed / tc.phiMin());
  return window;
}

std::string engineSpeedProblem(const Powertrain& powertrain, double engine_speed, double turbine_speed) {
  const EngineModel& engine = powertrain.engine;
  const double phi = turbine_speed / engine_speed;
  if (!powertrain.torque_converter.phiInRange(phi))
    return formatMessage("speed ratio phi = %.4f outside the converter table", phi);
  if (!engine.speedInRange(engine_speed))
    return formatMessage("engine speed %.0f rpm outside %.0f-%.0f rpm", engine_speed * kRadPerSecondToRpm,
                         engine.speedMin() * kRadPerSecondToRpm, engine.speedMax() * kRadPerSecondToRpm);
  return "";
}

OperatingPoint steadyOperatingPoint(const Powertrain& powertrain, int gear, double speed_kmh,
                                    double grade_percent) {
  const Gearbox& gearbox = powertrain.gearbox();
  const std::string item = pointLabel(gearbox, gear, speed_kmh, grade_percent);
  auto fail = [&](const std::string& message) -> void {
    throw NoSteadyOperatingPoint(item, "no steady operating point: " + message);
  };
  if (const std::string why = pointRequestProblem(speed_kmh, grade_percent); !why.empty()) fail(why);

  const GearKinematics kinematics = gearKinematics(gearbox, gearbox.gears[gear].engaged);
  const double ratio = kinematics.ratio;
  if (ratio <= 0.0) fail("it is a reverse gear; steady points are for forward driving");
  const double theta = gradeAngleFromPercent(grade_percent);
  OperatingPoint op;
  op.gear = gear;
  op.speed_kmh = speed_kmh;
  op.grade_percent = grade_percent;
  op.wheel_speed = powertrain.vehicle.wheelSpeedFromKmh(speed_kmh);
  op.wheel_torque = powertrain.vehicle.roadLoadTorque(op.wheel_speed, theta).value;
  op.torsion = powertrain.driveline.steadyTorsion(op.wheel_torque);
  op.output_speed = powertrain.driveline.steadyOutputSpeed(op.wheel_speed);
  op.turbine_speed = ratio * op.output_speed;
  const double required = op.wheel_torque / (powertrain.driveline.finalDrive() * ratio);
  op.turbine_torque = required;
  // Parameters within their limits can still combine to overflow (a denormal shaft stiffness
  // makes the torsion infinite): say so here rather than fail later on a NaN state.
  for (const auto& [value, what] : {std::pair<double, const char*>{op.wheel_torque, "wheel torque"},
                                    {op.torsion, "drive-shaft torsion T_w/k"},
                                    {op.turbine_speed, "turbine speed"},
                                    {required, "turbine torque"}})
    if (!std::isfinite(value))
      fail(std::string(what) + " is not a finite number: the powertrain's parameters are out of scale");

  const TorqueConverterModel& tc = powertrain.torque_converter;
  const EngineModel& engine = powertrain.engine;
  const double wt = op.turbine_speed;
  const EngineSpeedWindow window = engineSpeedWindow(powertrain, wt);
  if (window.lo > window.hi)
    fail(formatMessage("turbine speed %.0f rpm needs an engine speed outside %.0f-%.0f rpm for the converter's phi range",
                wt * kRadPerSecondToRpm, engine.speedMin() * kRadPerSecondToRpm, engine.speedMax() * kRadPerSecondToRpm));
  auto residual = [&](double we) { return tc.turbineTorque(we, wt, TableBounds::Extend).value - required; };
  // T_t rises with w_e where the root is (phi < 1): the first sign change from the low end.
  double we = firstRootFromBelow(residual, window.lo, window.hi, 1e-13);
  if (std::isnan(we))
    fail(formatMessage("the converter cannot deliver the %.1f N·m turbine torque at %.0f rpm turbine speed within the engine range (up to %.0f rpm)",
                required, wt * kRadPerSecondToRpm, window.hi * kRadPerSecondToRpm));
  for (int it = 0; it < 3; ++it) {  // Newton polish to round-off
    const Derivatives<2> t = tc.turbineTorque(we, wt, TableBounds::Extend);
    if (t.gradient[0] == 0.0) break;
    we -= (t.value - required) / t.gradient[0];
  }
  op.engine_speed = we;
  op.phi = wt / we;
  if (const std::string why = engineSpeedProblem(powertrain, we, wt); !why.empty()) fail(why);
  op.pump_torque = tc.pumpTorque(we, wt).value;
  op.friction_torque = engine.frictionTorque(we).value;
  op.indicated_torque = op.friction_torque + op.pump_torque;
  op.fuel = engine.fuelForIndicatedTorque(op.indicated_torque);
  if (op.fuel < 0.0)
    fail(formatMessage("the engine would need negative fuel (%.2f mg): the road drives the engine", op.fuel));
  if (op.fuel > engine.fuelMax())
    fail(formatMessage("fuel %.1f mg above the engine's maximum %.1f mg", op.fuel, engine.fuelMax()));
  const double margin = engine.fullLoadMargin(we, op.fuel).value;
  if (margin < 0.0)
    fail(formatMessage("engine torque %.0f N·m above the full-load curve at %.0f rpm", op.indicated_torque - op.friction_torque,
                we * kRadPerSecondToRpm));

  op.body_speeds = kinematics.body_speeds * op.turbine_speed;
  const PowertrainDynamics model = PowertrainDynamics::inGear(powertrain, gear, grade_percent);
  op.state = model.stateFromBodySpeeds(we, op.body_speeds, op.torsion, op.wheel_speed);
  op.control = Eigen::VectorXd::Constant(1, op.fuel);
  PowertrainDynamicsData data = model.createData();
  try {
    model.calc(data, op.state, op.control);
  } catch (const std::domain_error& e) {  // a table or the pump speed left its domain
    fail(e.what());
  }
  op.reaction_torques.resize(model.outputs().L);
  for (int l = 0; l < model.outputs().L; ++l)
    op.reaction_torques[l] = data.values[model.nx() + model.outputs().reactionTorque(l)];
  return op;
}

}  // namespace atshift
