#pragma once
// TorqueConverterModel: the static torque converter of docs/model.md §9 (the paper's (4), (5)).
//
// Variables and units: engine (pump) speed w_e [rad/s], turbine speed w_t [rad/s], torques
// [N·m]. With n_e = w_e·30/pi [rpm]:
//
//   speed ratio          phi = w_t / w_e
//   pump torque (4)      T_p = MP1000(phi) · (n_e/1000)²  =  C · w_e² · MP1000(phi),
//                        C = (30 / (1000·pi))²
//   turbine torque (5)   T_t = xi(phi) · T_p  =  C · w_e² · N(phi),   N = xi · MP1000
//                        (erratum: the paper prints T_t = MP1000(phi)·xi(phi), which drops
//                        the speed factor; the torque then would not scale with speed²)
//
// MP1000 and xi are natural cubic splines over phi (cubic_spline.hpp). Both torques have the
// form T = C·w_e²·F(w_t/w_e), homogeneous of degree 2 in (w_e, w_t); with F, F', F'' at phi
// the derivatives are
//
//   dT/dw_e = C·w_e·(2F − phi·F')        dT/dw_t = C·w_e·F'
//   d²T/dw_e² = C·(2F − 2·phi·F' + phi²·F'')
//   d²T/dw_e dw_t = C·(F' − phi·F'')     d²T/dw_t² = C·F''.
//
// The pump inertia J_tc,p is carried here and added to the engine side by the powertrain
// dynamics ((3): (J_e + J_tc,p)·dw_e/dt = T_i − T_fr − T_p).
//
// Preconditions: w_e > 0 (phi is undefined at a standing engine; the engine speed range keeps
// the optimiser away from it). With TableBounds::Check a phi outside either table, or
// w_e <= 0, throws std::domain_error; with TableBounds::Extend the end cubics are continued.
// No workspace, no allocation.

#include <vector>

#include "atshift/numerics/cubic_spline.hpp"
#include "atshift/numerics/derivatives.hpp"
#include "atshift/numerics/units.hpp"

namespace atshift {

/// The `torque_converter:` section of a powertrain file.
struct TorqueConverterParameters {
  double pump_inertia = 0.0;         ///< J_tc,p [kg·m²]
  std::vector<double> mp1000_phi;    ///< speed ratios of the MP1000 table
  std::vector<double> mp1000_torque; ///< pump torque at 1000 rpm [N·m]
  std::vector<double> xi_phi;        ///< speed ratios of the torque-ratio table
  std::vector<double> xi;            ///< torque ratio T_t/T_p [-]
};

class TorqueConverterModel {
 public:
  /// C = (30/(1000·pi))²: T_p = C·w_e²·MP1000(phi) with w_e in rad/s.
  static constexpr double kSpeedFactor =
      (kRadPerSecondToRpm / 1000.0) * (kRadPerSecondToRpm / 1000.0);

  /// Validates against parameter_limits.hpp (std::invalid_argument) and builds the splines.
  explicit TorqueConverterModel(TorqueConverterParameters parameters);

  const TorqueConverterParameters& parameters() const { return p_; }
  double pumpInertia() const { return p_.pump_inertia; }
  const CubicSpline& mp1000() const { return mp1000_; }
  const CubicSpline& torqueRatio() const { return xi_; }

  /// The phi interval both tables cover (the converter's operating range).
  double phiMin() const;
  double phiMax() const;
  bool phiInRange(double phi) const { return phi >= phiMin() && phi <= phiMax(); }

  /// The speed ratio phi = w_t/w_e with its derivatives in (w_e, w_t): the one definition the
  /// converter's torques and the dynamics' speed-ratio output share (w_e > 0).
  static Derivatives<2> speedRatio(double w_e, double w_t);

  /// T_p(w_e, w_t) (4); variables (w_e, w_t).
  Derivatives<2> pumpTorque(double w_e, double w_t, TableBounds bounds = TableBounds::Check) const;
  /// T_t(w_e, w_t) = xi(phi)·T_p (5, corrected); variables (w_e, w_t).
  Derivatives<2> turbineTorque(double w_e, double w_t,
                               TableBounds bounds = TableBounds::Check) const;

  /// xi(phi)·MP1000(phi) with derivatives in phi: turbine torque at 1000 rpm.
  Derivatives1D turbineTorqueAt1000(double phi, TableBounds bounds = TableBounds::Check) const;

 private:
  void checkPumpSpeed(double w_e, TableBounds bounds) const;

  TorqueConverterParameters p_;
  CubicSpline mp1000_;
  CubicSpline xi_;
};

}  // namespace atshift
