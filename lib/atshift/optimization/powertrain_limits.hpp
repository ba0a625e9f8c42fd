#pragma once
// The limits every phase of a shift puts on the powertrain's outputs (docs/model.md §15), as path
// constraints of an OCP whose h holds the outputs y of `model` from index `offset` on (offset = nx
// for the torque-controlled phases, nx + the pressure states for the actuated ones):
//
//   T_i − T_fr − T_e,max(w_e) <= 0                 the full-load curve
//   phi in [phi_min, phi_max]                      the converter table (state only: along every RK4 step)
//   |rho_l| <= capacity_l                          every locked element's reaction, except those
//                                                  listed in `own_capacity` (actuated elements
//                                                  whose capacity is C(p, 0) at their pressure)
// and the friction direction of a slipping element k with known sign sigma (model.md §14):
//   sigma·slip_k in [0, largest]                   state only; `largest` the end of an actuator's
//                                                  friction table, or infinity
// and, where the files give them, the load limits (docs/model.md §15, "Load limits"):
//   |T_w| <= shaft_torque_limit                    T_w (19) = k·x_flex + c·(w_out/gamma_fd − w_w) is
//                                                  linear in the state alone: along every RK4 step,
//                                                  so that the shaft keeps it between the nodes
//   |F_j| <= tooth_force_limit_j                   every gearset with a limit; F_j (the set's
//                                                  constraint multiplier, powertrain_dynamics.hpp)
//                                                  depends on the element torques: both ends of
//                                                  every interval, as the reactions
// Their derivatives are the outputs' own, exact (L·z + C·p(z)). Each row is divided by its limit
// (OutputBound::scale), so that Ipopt sees it in [-1, 1]: unscaled, an inactive limit far above
// the loads slows Ipopt's barrier parameter down (ocp_problem.hpp). The torque-controlled shift
// problems impose them (shift_problem.hpp); the actuated ones do not yet.

#include <vector>

#include "atshift/ocp/ocp_problem.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"

namespace atshift {

std::vector<ocp::OutputBound> powertrainLimits(const PowertrainDynamics& model, int offset,
                                               const std::vector<int>& own_capacity = {});

std::vector<ocp::OutputBound> loadLimits(const PowertrainDynamics& model, int offset);

/// The powertrain without its load limits (the shaft's and every gearset's): the paper's
/// unconstrained problem (`--no-load-limits`). Its gearbox model is rebuilt when a gearset had one.
Powertrain withoutLoadLimits(const Powertrain& powertrain);
/// Whether the powertrain gives any load limit.
bool hasLoadLimits(const Powertrain& powertrain);

ocp::OutputBound slipDirection(const PowertrainDynamics& model, int offset, int slipping, double sigma,
                               double largest = ocp::kInfinity);

}  // namespace atshift
