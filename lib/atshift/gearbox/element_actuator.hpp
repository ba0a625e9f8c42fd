#pragma once
// ElementActuator: the hydraulic actuator of one shift element, as declared under the element's
// `actuator:` key in a gearbox file (docs/formats.md §2.4, docs/model.md §19). A plain value type;
// its model (the capacity C(p, s), the smooth positive part, the pressure lag) is
// ClutchActuatorModel (powertrain/components/clutch_actuator.hpp), and its ranges are checked
// there and by the loader from one table (parameter_limits.hpp).
//
//   pressure lag          tau_p·dp/dt = p_c − p,   p_c in [0, p_max]
//   capacity              C(p, s) = mu(|s|)·n·r_m·A·pos(p − p_ret)
//   the element's capacity of the gear and shift problems (model.md §4) is
//                         C(p_max, 0) = mu(0)·n·r_m·A·(p_max − p_ret)
//   fill                  from the shift command the on-coming element's pressure stays at or
//                         below p_ret for fill_time: its piston strokes, the plates do not touch.

#include <vector>

namespace atshift {

struct ElementActuator {
  double piston_area = 0.0;             ///< A [m²]
  long friction_surfaces = 0;           ///< n, the friction interfaces of the pack
  double mean_radius = 0.0;             ///< r_m [m]
  double return_spring_pressure = 0.0;  ///< p_ret [Pa]: below it the plates do not touch
  double max_pressure = 0.0;            ///< p_max [Pa]: the largest command
  double time_constant = 0.0;           ///< tau_p [s] of the pressure lag
  double fill_time = 0.0;               ///< [s] before an on-coming element can carry torque
  std::vector<double> friction_slip;    ///< slip speeds |s| of the friction table [rad/s], from 0
  std::vector<double> friction_mu;      ///< mu(|s|) [-]; mu(0) is the static coefficient

  /// n·r_m·A [m³]: torque per pascal of contact pressure and unit friction coefficient.
  double torquePerPressure() const { return static_cast<double>(friction_surfaces) * mean_radius * piston_area; }
  /// C(p_max, 0) with the exact positive part [N·m]: the element's capacity. friction_mu[0] is
  /// mu(0) because the table starts at zero slip (a condition of a valid table).
  double staticCapacityAtMaxPressure() const {
    return friction_mu.empty() ? 0.0 : friction_mu.front() * torquePerPressure() * (max_pressure - return_spring_pressure);
  }
};

}  // namespace atshift
