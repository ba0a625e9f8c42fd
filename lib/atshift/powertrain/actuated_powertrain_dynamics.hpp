#pragma once
// ActuatedPowertrainDynamics: the powertrain's dynamics with some shift elements driven by their
// hydraulic actuators (docs/model.md §19), composed over PowertrainDynamics (powertrain_dynamics.hpp)
// of the same locked and slipping sets. Pressures are states and pressure commands controls; a
// slipping element's torque is no longer a control but its friction torque at its pressure:
//
// State   x_a = [ x ; p_0 .. p_{m-1} ]          x the base state (nx), p the channels' pressures
// Control u_a = [ u_f ; c_0 .. c_{m-1} ]        c the pressure commands
// Pressures and commands are in bar (kPascalPerBar, numerics/units.hpp), the actuators' own
// functions in Pa: C(kPascalPerBar·p, v), whose derivatives in p carry the factor.
//
//   dx/dt   = f(x, u(x_a, u_a))                 the base dynamics, u = [u_f; tau_0 .. tau_{s-1}]
//   dp_k/dt = (c_k − p_k) / tau_p,k             the pressure lag of channel k
//   tau_j   = −sigma_j · C_j(p_j, sigma_j·s_j(x))   for every slipping element j (each must have
//                                               a Slipping channel): friction against the slip's
//                                               known direction sigma_j (model.md §14), at the slip
//                                               speed v = sigma_j·s_j (>= 0 where the problem's
//                                               slip-direction constraints hold)
//
// Channels are the elements whose pressures the phase tracks, each in one role:
//   Slipping  a slipping element of the base: its torque as above.
//   Holding   a locked element of the base that may let go (an off-going element in the torque
//             phase, an on-coming one after it locked): its reaction rho (a base output) must stay
//             within C(p, 0); the two margins C(p, 0) − rho >= 0 and C(p, 0) + rho >= 0 are outputs.
//   Open      an element that is neither locked nor slipping in the base and carries no torque
//             (the on-coming element while it fills): only its pressure evolves.
//
// Values h_a = [ f (nx) ; dp/dt (m) ; y (the base outputs, ny) ; channel outputs ], the channel
// outputs in channel order: Slipping [tau, C(p, v)], Holding [C(p,0) − rho, C(p,0) + rho],
// Open [C(p, 0)] (see ActuatedLayout).
//
// Derivatives by the chain rule through z = Phi(z_a), z = [x; u] the base's variables:
//   dh/dz_a         = (dh_base/dz)·Phi'  for the base rows, plus the channels' own terms
//   Hessian of w'h  = Phi'ᵀ·H_base(w_base)·Phi' + Σ_j (w_base'·dh_base/dtau_j + w_tau_j)·∇²tau_j
//                     + Σ_k w_C,k·∇²C_k
// where w_base folds the holding margins' weights onto the reaction rows they contain. tau_j and
// C depend on (p_j, x) through v = sigma·s(x), s linear in x, so ∇²tau_j has the entries
// −sigma·C_pp (p,p), −C_pv·s (p,x) and −sigma·C_vv·s·sᵀ (x,x). Exact, and allocation-free: every
// buffer is in ActuatedPowertrainDynamicsData.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "atshift/core/debug_check.hpp"
#include "atshift/numerics/units.hpp"
#include "atshift/powertrain/components/clutch_actuator.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"

namespace atshift {

enum class ActuatedRole { Slipping, Holding, Open };

struct ActuatedChannel {
  int element = 0;                ///< shift-element index (it must have an actuator)
  ActuatedRole role = ActuatedRole::Open;
  double slip_sign = 0.0;         ///< sigma, ±1, for a Slipping channel; unused otherwise
};

/// Index layout of x_a, u_a and h_a.
struct ActuatedLayout {
  int nx = 0;   ///< base states
  int ny = 0;   ///< base outputs
  int m = 0;    ///< channels
  std::vector<int> output_offset;  ///< per channel: its first channel output, relative to channelOutputs()
  int channel_outputs = 0;

  int pressure(int k) const { return nx + k; }
  static constexpr int fuel() { return 0; }
  int command(int k) const { return 1 + k; }
  int baseOutput(int i) const { return nx + m + i; }  ///< base output i (OutputLayout index)
  int channelOutputs() const { return nx + m + ny; }
  int channelOutput(int k, int which) const { return channelOutputs() + output_offset[k] + which; }
  /// Slipping: [torque, capacity]; Holding: [margin below (C − rho), margin above (C + rho)]; Open: [C(p, 0)].
  int size() const { return nx + m + ny + channel_outputs; }
};

struct ActuatedPowertrainDynamicsData {
  PowertrainDynamicsData base;
  Eigen::VectorXd u_base;        ///< [u_f; tau]
  Eigen::MatrixXd phi;           ///< dz/dz_a, nz_base × nz_a
  Eigen::VectorXd base_weights;  ///< w_base
  Eigen::RowVectorXd torque_weights;  ///< w_base'·dh_base/dz, 1 × nz_base
  Eigen::MatrixXd h_phi;         ///< H_base·Phi', nz_base × nz_a
  Eigen::MatrixXd jacobian_phi;  ///< (dh_base/dz)·Phi', nh_base × nz_a
  /// Per channel: C(p, v) with derivatives in (p, v) (Slipping), or C(p, 0) in (p, ·) (the others).
  std::vector<Derivatives<2>> capacity;
  Eigen::VectorXd values;        ///< h_a
  Eigen::MatrixXd jacobian;      ///< dh_a/dz_a
  Eigen::MatrixXd hessian;       ///< of w'h_a, nz_a × nz_a
  ModelTag model;
};

class ActuatedPowertrainDynamics {
 public:
  /// Throws std::invalid_argument when a channel's element has no actuator, an element appears
  /// twice, a role does not match the base (Slipping: one of base.slipping(); Holding: one of
  /// base.locked(); Open: neither), a Slipping sign is not ±1, or a slipping element of the base
  /// has no Slipping channel. `width_fraction` is the actuators' smoothing (clutch_actuator.hpp).
  ActuatedPowertrainDynamics(PowertrainDynamics base, std::vector<ActuatedChannel> channels,
                             double width_fraction = ClutchActuatorModel::kDefaultWidthFraction);

  const PowertrainDynamics& base() const { return base_; }
  const std::vector<ActuatedChannel>& channels() const { return channels_; }
  const ClutchActuatorModel& actuator(int k) const { return actuators_[k]; }
  const ActuatedLayout& layout() const { return layout_; }
  int nx() const { return layout_.nx + layout_.m; }
  int nu() const { return 1 + layout_.m; }
  int nh() const { return layout_.size(); }
  /// The channel of `element`, or -1.
  int channelOf(int element) const;
  /// Channel k's index in base().slipping() (the base's torque control j = 1 + index), or −1
  /// when the channel is not Slipping.
  int baseSlippingIndex(int k) const { return base_slipping_[static_cast<std::size_t>(k)]; }
  /// d s_k/dx for channel k's element (its slip, linear in the base state; nx entries).
  const Eigen::VectorXd& slipGradient(int k) const { return slip_rows_[k]; }

  ActuatedPowertrainDynamicsData createData() const;
  void calc(ActuatedPowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds = TableBounds::Check) const;
  void calcDiff(ActuatedPowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds = TableBounds::Check) const;
  /// The Hessian of weights'h_a into data.hessian (self-contained: it evaluates what it needs).
  void calcHessian(ActuatedPowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& u, const Eigen::Ref<const Eigen::VectorXd>& weights,
                   TableBounds bounds = TableBounds::Check) const;

 private:
  /// The base control u = [u_f; tau(x, p)] and, with `derivatives`, Phi' = dz/dz_a.
  void mapToBase(ActuatedPowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds, bool derivatives) const;
  void writeValues(ActuatedPowertrainDynamicsData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& u, TableBounds bounds) const;
  int baseRow(int i) const { return i < layout_.nx ? i : i + layout_.m; }  ///< base row i in h_a

  ModelTag tag_;
  PowertrainDynamics base_;
  std::vector<ActuatedChannel> channels_;
  std::vector<ClutchActuatorModel> actuators_;
  ActuatedLayout layout_;
  std::vector<Eigen::VectorXd> slip_rows_;   // per channel, nx (zero for a brake's housing side)
  std::vector<int> base_torque_channel_;     // per base slipping element j: its channel
  std::vector<int> base_slipping_;           // per channel: its index in base().slipping() (Slipping), else -1
  std::vector<int> holding_reaction_;        // per channel: its base reaction output (Holding), else -1
};

}  // namespace atshift
