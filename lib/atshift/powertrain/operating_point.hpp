#pragma once
// Steady operating point of the powertrain in a gear (docs/model.md §12): every time derivative of
// the gear's dynamics zero.
//
//   w_w = v / r_w,  T_w = T_load(w_w, theta)              wheel torque carries the road load (22)
//   w_out = gamma_fd·w_w,  x_flex = T_w / k                no shaft twist rate (21), (19)
//   w_t = gamma_g·w_out,  T_t = T_w / (gamma_fd·gamma_g)   lossless gear statics
//   T_t(w_e, w_t) = C·w_e²·xi(phi)·MP1000(phi) = T_t       converter balance for w_e (4), (5)
//   u_f = (T_fr(w_e) + T_p(w_e, w_t)) / (dT_i/du_f)        engine balance (2), (3)
//
// For a fixed w_t and a positive required turbine torque, T_t grows with w_e on phi < 1, so
// the root is unique there; it is bracketed on the engine's speed range and the converter
// table's phi range, then found by bisection and polished by Newton steps, so that f = 0 to
// round-off. A point the powertrain cannot hold (engine speed out of range, phi outside the
// converter table, fuel above its maximum or below zero, the full-load curve exceeded) is a
// NoSteadyOperatingPoint naming the gear, the speed and the violated limit.

#include <Eigen/Core>
#include <string>

#include "atshift/core/domain_error.hpp"
#include "atshift/powertrain/powertrain.hpp"

namespace atshift {

struct OperatingPoint {
  int gear = 0;
  double speed_kmh = 0.0, grade_percent = 0.0;
  double engine_speed = 0.0, turbine_speed = 0.0, output_speed = 0.0, wheel_speed = 0.0;  ///< rad/s
  double phi = 0.0;
  double fuel = 0.0;  ///< u_f [mg per cycle and cylinder]
  double indicated_torque = 0.0, friction_torque = 0.0, pump_torque = 0.0, turbine_torque = 0.0;
  double wheel_torque = 0.0, torsion = 0.0;
  double wheel_acceleration = 0.0;  ///< dw_w/dt [rad/s²]: 0 at a steady point (quasi_steady_point.hpp)
  double acceleration = 0.0;        ///< vehicle acceleration [m/s²]
  bool full_load = false;           ///< the fuel is capped at the full-load curve (quasi-steady points)
  Eigen::VectorXd body_speeds;       ///< every body [rad/s]
  Eigen::VectorXd reaction_torques;  ///< per engaged element, in the gear's order [N·m]
  Eigen::VectorXd state;             ///< x of the gear's dynamics
  Eigen::VectorXd control;           ///< u of the gear's dynamics: [u_f]
};

/// The gear cannot hold the vehicle at that speed and grade: item() is "gear G at V km/h",
/// detail() "no steady operating point: " and the limit.
struct NoSteadyOperatingPoint : DomainError {
  using DomainError::DomainError;
};

/// "gear G at V km/h[ on a P % grade]": what a point's messages name.
std::string pointLabel(const Gearbox& gearbox, int gear, double speed_kmh, double grade_percent);
/// Why no point can be asked for at this speed and grade (speed in (0, 500] km/h, grade within
/// its limit), or "" when one can.
std::string pointRequestProblem(double speed_kmh, double grade_percent);

/// The engine speeds an operating point with this turbine speed may have: the engine's speed
/// range and the converter table's phi range (lo > hi when there are none).
struct EngineSpeedWindow {
  double lo, hi;
};
EngineSpeedWindow engineSpeedWindow(const Powertrain& powertrain, double turbine_speed);

/// Why an engine speed cannot hold a point with this turbine speed (phi outside the converter
/// table, or the engine out of its speed range), or "" when it can.
std::string engineSpeedProblem(const Powertrain& powertrain, double engine_speed, double turbine_speed);

OperatingPoint steadyOperatingPoint(const Powertrain& powertrain, int gear, double speed_kmh,
                                    double grade_percent = 0.0);

}  // namespace atshift
