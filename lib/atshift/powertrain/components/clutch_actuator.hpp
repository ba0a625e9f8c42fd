#pragma once
// ClutchActuatorModel: the hydraulic actuator of a wet multi-plate shift element, docs/model.md
// §19 (beyond the paper, whose assumption 5 is perfect fill with torques applied directly).
//
// Variables and units: clutch pressure p and its command p_c [Pa], slip speed magnitude
// v = |s| >= 0 [rad/s], torques [N·m]. With the parameters of ElementActuator
// (gearbox/element_actuator.hpp):
//
//   pressure lag           dp/dt = (p_c − p) / tau_p
//   contact pressure       pos(p − p_ret),  pos(x) = ½·(x + sqrt(x² + ε²))
//   capacity               C(p, v) = mu(v) · k · pos(p − p_ret),   k = n·r_m·A
//   element capacity       C(p_max, 0) with the exact positive part: mu(0)·k·(p_max − p_ret)
//
// Why a smooth positive part: the optimiser needs C twice continuously differentiable in p, and
// max(0, p − p_ret) has a kink at the kiss point. pos is C∞, convex, above max(0, x) by at most
// ε/2 (at x = 0) and by ε²/(4|x|) far from it; pos'(x) = ½(1 + x/r), pos''(x) = ε²/(2 r³) with
// r = sqrt(x² + ε²). The width is ε = width_fraction·(p_max − p_ret), 1 % by default: 0.16 bar
// for a 16 bar pack, the order of the pressure band over which a real pack's cushion (wave)
// springs take up the last clearance, so the smoothing stands for a softness the real clutch has
// too. At p = p_ret the pack carries ε/2 = 0.5 % of its capacity; vented (p = 0) about
// ε²/(4·p_ret), 0.03 % for the reference values: a drag of the order of a real open pack's.
// The results must not depend on it: the tests halve ε (issue 13).
//
// mu is a natural cubic spline over v (C2 like every table, numerics/cubic_spline.hpp); its first
// abscissa is 0, so mu(0) is the static coefficient. v is the slip's magnitude: the shift
// problems know each slip's sign sigma (docs/model.md §14) and pass v = sigma·s, which keeps C
// smooth where |s| is not. Queries outside the table follow TableBounds: an error in simulation,
// the end cubic continued for the optimiser, which bounds v to the table instead.
// No workspace, no allocation.

#include <string>

#include "atshift/gearbox/element_actuator.hpp"
#include "atshift/numerics/cubic_spline.hpp"
#include "atshift/numerics/derivatives.hpp"

namespace atshift {

class ClutchActuatorModel {
 public:
  /// ε = kDefaultWidthFraction·(p_max − p_ret), see the header.
  static constexpr double kDefaultWidthFraction = 0.01;

  /// Validates against parameter_limits.hpp and checkActuatorConsistency (std::invalid_argument
  /// naming `item`, e.g. "shift_elements.K3.actuator") and builds the friction spline.
  /// `width_fraction` must be in (0, 1].
  ClutchActuatorModel(ElementActuator parameters, std::string item,
                      double width_fraction = kDefaultWidthFraction);

  const ElementActuator& parameters() const { return p_; }
  const CubicSpline& friction() const { return mu_; }
  double smoothingWidth() const { return width_; }  ///< ε [Pa]
  double timeConstant() const { return p_.time_constant; }
  double maxPressure() const { return p_.max_pressure; }
  double returnSpringPressure() const { return p_.return_spring_pressure; }
  double fillTime() const { return p_.fill_time; }
  double maxSlipSpeed() const { return mu_.xMax(); }  ///< the friction table's last slip speed

  /// pos(p − p_ret) with its derivatives in p [Pa].
  Derivatives1D contactPressure(double p) const;
  /// mu(v), v = |s| [rad/s].
  Derivatives1D frictionCoefficient(double v, TableBounds bounds = TableBounds::Check) const {
    return mu_.evaluate(v, bounds);
  }
  /// C(p, v) [N·m]; variables (p, v).
  Derivatives<2> capacity(double p, double v, TableBounds bounds = TableBounds::Check) const;
  /// C(p, 0), the most a locked element at pressure p can hold, with its derivatives in p.
  Derivatives1D staticCapacity(double p) const;
  /// The pressure at which the static capacity is `torque` (0 < torque): the inverse of
  /// staticCapacity, p_ret + y − ε²/(4y) with y = torque/(mu(0)·k).
  double pressureForStaticCapacity(double torque) const;
  /// dp/dt = (p_c − p)/tau_p.
  double pressureRate(double p, double command) const { return (command - p) / p_.time_constant; }

 private:
  ElementActuator p_;
  CubicSpline mu_;
  double width_;
};

/// What makes an actuator inconsistent beyond the per-value ranges (mu in (0, 1] is one of those,
/// kClutchFrictionCoefficient): p_max <= p_ret, a friction table that does not start at zero slip
/// or is not a valid table. Returns an empty string when there is nothing; otherwise the message,
/// with `*key` set to the offending key ("max_pressure", "friction.slip_rad_s") for the loader's line.
std::string checkActuatorConsistency(const ElementActuator& actuator, std::string* key = nullptr);

}  // namespace atshift
