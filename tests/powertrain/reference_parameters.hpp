#pragma once
// The reference powertrain (gearboxes/a40g-hauler.yaml) as parameters built in code, so the
// component tests do not depend on the loader.

#include "atshift/powertrain/components/driveline.hpp"
#include "atshift/powertrain/components/engine_model.hpp"
#include "atshift/powertrain/components/torque_converter.hpp"
#include "atshift/powertrain/components/vehicle_model.hpp"

namespace atshift::testing {

inline EngineParameters referenceEngine() {
  EngineParameters p;
  p.cylinders = 6;
  p.indicated_efficiency = 0.45;
  p.heating_value = 42.9e6;
  p.inertia = 3.5;
  p.friction = {1.0e-3, 0.15, 90.0};
  p.fuel_max = 300;
  p.speed_min_rpm = 600;
  p.speed_max_rpm = 2100;
  p.max_torque_rpm = {500, 600, 800, 1000, 1200, 1400, 1600, 1800, 2000, 2100, 2200};
  p.max_torque = {1000, 1400, 2000, 2525, 2525, 2500, 2300, 1950, 1600, 1250, 600};
  return p;
}

inline TorqueConverterParameters referenceConverter() {
  TorqueConverterParameters p;
  p.pump_inertia = 1.2;
  for (int i = 0; i <= 26; ++i) {
    p.mp1000_phi.push_back(0.05 * i);
    p.xi_phi.push_back(0.05 * i);
  }
  p.mp1000_torque = {900.0, 940.5, 972.0, 994.5, 1008.0, 1012.5, 1008.0, 994.5, 972.0,
                     940.5, 900.0, 850.5, 792.0, 724.5, 648.0, 562.5, 468.0, 364.5,
                     252.0, 130.5, 0.0, -139.5, -288.0, -445.5, -612.0, -787.5, -972.0};
  p.xi = {2.1,    2.0353, 1.9706, 1.9059, 1.8412, 1.7765, 1.7118, 1.6471, 1.5824,
          1.5176, 1.4529, 1.3882, 1.3235, 1.2589, 1.1944, 1.1308, 1.0714, 1.0269,
          1.0067, 1.0014, 1.0003, 1.0,    1.0,    1.0,    1.0,    1.0,    1.0};
  return p;
}

inline DrivelineParameters referenceDriveline() {
  DrivelineParameters p;  // no shaft torque limit: the paper's problem
  p.final_drive = 20.0;
  p.shaft_stiffness = 1.2e6;
  p.shaft_damping = 2.0e4;
  return p;
}

inline VehicleParameters referenceVehicle() {
  return VehicleParameters{70000, 0.85, 1500, 11.0, 0.7, 0.03, 1.2, 9.81};
}

}  // namespace atshift::testing
