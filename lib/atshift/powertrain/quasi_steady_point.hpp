#pragma once
// Quasi-steady operating point (docs/model.md §12): the powertrain accelerating as one rigid
// body in a gear under a given fuel, the ends of a shift with a pedal position.
//
// In gear g at vehicle speed v every body turns at the gear's kinematics (w = w_t·G, w_t =
// gamma_g·gamma_fd·w_w), the shaft twist is constant (dx_flex/dt = 0, so w_out = gamma_fd·w_w)
// and the converter speed ratio is held (w_t·dw_e/dt = w_e·dw_t/dt). Then every speed is
// proportional to w_w, and the state moves along
//
//     f(x, u) = a·d,    d = [w_e, w_t, 0, w_w] / w_w,    a = dw_w/dt,
//
// with the engine, transmission and wheel rows of f (PowertrainDynamics in the gear; the
// torsion row holds by the kinematics). The unknowns are w_e, x_flex and a. f is linear in
// x_flex, so for a given w_e the transmission and wheel rows give x_flex and a by a 2 × 2
// solve (with f evaluated at two torsions), and the engine row leaves one equation in w_e,
// bracketed on the engine's speed range and the converter table's phi range and solved by
// bisection to round-off.
//
// The fuel is `fuel`, capped at the full-load curve at w_e (an engine controller cannot
// deliver more; `full_load` says when the cap is active). With the fuel of the steady point
// the solution is the steady point (a = 0). A point the powertrain cannot reach (no engine
// speed balances, phi or the engine speed out of range) is a NoSteadyOperatingPoint naming
// the gear, the speed and the violated limit.

#include "atshift/powertrain/operating_point.hpp"
#include "atshift/powertrain/powertrain.hpp"

namespace atshift {

/// The fuel a pedal position demands: p·fuel_max, p in [0, 1] (std::invalid_argument otherwise).
double pedalFuel(const Powertrain& powertrain, double pedal);

/// The accelerating point in `gear` at `speed_kmh` under `fuel` [mg] (see above); its
/// `wheel_acceleration` and `acceleration` are a and a·r_w.
OperatingPoint quasiSteadyOperatingPoint(const Powertrain& powertrain, int gear, double speed_kmh, double fuel,
                                         double grade_percent = 0.0);

}  // namespace atshift
