#include "atshift/powertrain/components/torque_converter.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "atshift/powertrain/components/parameter_limits.hpp"

namespace atshift {
namespace {
TorqueConverterParameters validated(TorqueConverterParameters p) {
  requireWithinLimit(p.pump_inertia, limits::kPumpInertia, "torque_converter.pump_inertia");
  for (double phi : p.mp1000_phi) requireWithinLimit(phi, limits::kSpeedRatio, "torque_converter.mp1000.phi");
  for (double t : p.mp1000_torque) requireWithinLimit(t, limits::kMp1000Torque, "torque_converter.mp1000.torque");
  for (double phi : p.xi_phi) requireWithinLimit(phi, limits::kSpeedRatio, "torque_converter.torque_ratio.phi");
  for (double xi : p.xi) requireWithinLimit(xi, limits::kTorqueRatio, "torque_converter.torque_ratio.xi");
  return p;
}

/// T = C·w_e²·F(phi) and its derivatives in (w_e, w_t), from F, F', F'' at phi (header).
Derivatives<2> homogeneousQuadratic(double w_e, double phi, const Derivatives1D& f) {
  const double c = TorqueConverterModel::kSpeedFactor;
  Derivatives<2> out;
  out.value = c * w_e * w_e * f.value;
  out.gradient << c * w_e * (2.0 * f.value - phi * f.first), c * w_e * f.first;
  const double ee = c * (2.0 * f.value - 2.0 * phi * f.first + phi * phi * f.second);
  const double et = c * (f.first - phi * f.second);
  out.hessian << ee, et, et, c * f.second;
  return out;
}
}  // namespace

TorqueConverterModel::TorqueConverterModel(TorqueConverterParameters parameters)
    : p_(validated(std::move(parameters))),
      mp1000_(p_.mp1000_phi, p_.mp1000_torque, "torque_converter.mp1000 [phi]"),
      xi_(p_.xi_phi, p_.xi, "torque_converter.torque_ratio [phi]") {}

double TorqueConverterModel::phiMin() const { return std::max(mp1000_.xMin(), xi_.xMin()); }
double TorqueConverterModel::phiMax() const { return std::min(mp1000_.xMax(), xi_.xMax()); }

void TorqueConverterModel::checkPumpSpeed(double w_e, TableBounds bounds) const {
  if (bounds == TableBounds::Check && !(w_e > 0.0)) {
    std::ostringstream out;
    out << "torque converter: pump (engine) speed must be positive to define phi = w_t/w_e, got "
        << w_e << " rad/s";
    throw std::domain_error(out.str());
  }
}

Derivatives<2> TorqueConverterModel::speedRatio(double w_e, double w_t) {
  Derivatives<2> phi;
  phi.value = w_t / w_e;
  phi.gradient << -w_t / (w_e * w_e), 1.0 / w_e;
  phi.hessian << 2.0 * w_t / (w_e * w_e * w_e), -1.0 / (w_e * w_e), -1.0 / (w_e * w_e), 0.0;
  return phi;
}

Derivatives<2> TorqueConverterModel::pumpTorque(double w_e, double w_t, TableBounds bounds) const {
  checkPumpSpeed(w_e, bounds);
  const double phi = speedRatio(w_e, w_t).value;
  return homogeneousQuadratic(w_e, phi, mp1000_.evaluate(phi, bounds));
}

Derivatives1D TorqueConverterModel::turbineTorqueAt1000(double phi, TableBounds bounds) const {
  const Derivatives1D m = mp1000_.evaluate(phi, bounds);
  const Derivatives1D x = xi_.evaluate(phi, bounds);
  return Derivatives1D{m.value * x.value, m.first * x.value + m.value * x.first,
                       m.second * x.value + 2.0 * m.first * x.first + m.value * x.second};
}

Derivatives<2> TorqueConverterModel::turbineTorque(double w_e, double w_t,
                                                   TableBounds bounds) const {
  checkPumpSpeed(w_e, bounds);
  const double phi = speedRatio(w_e, w_t).value;
  return homogeneousQuadratic(w_e, phi, turbineTorqueAt1000(phi, bounds));
}

}  // namespace atshift
