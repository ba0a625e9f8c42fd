#pragma once
// The end of a shift with a pedal position (docs/model.md §12 and §15): x(t_f) is a
// quasi-steady point of the target gear at whatever speed the vehicle has then. As final
// conditions on the inertia phase's end state x (ocp::OcpProblem::final_conditions):
//
//   S·x = 0                      every on-coming slip zero (the target gear's kinematics)
//   f_flex = 0                   the shaft twist constant
//   (f_e·w_w − f_w·w_e)/w_ref = 0   the engine speed moves with the wheel   (f ∥ the rigid-body
//   (f_t·w_w − f_w·w_t)/w_ref = 0   the turbine speed moves with the wheel   direction [w_e, w_t, 0, w_w])
//
// with f = f_h(x_h, u_f) the target gear's dynamics (PowertrainDynamics::inGear, its holding
// torques after t_f) at its state x_h = P·x (ShiftProblem::synchronisation) under the end fuel,
// and w_ref the wheel speed of the reference end point (a constant that gives the two product
// rows the units of an acceleration). With the acceleration a = f_w eliminated, these are the
// equations of quasiSteadyOperatingPoint (quasi_steady_point.hpp): nx − 1 conditions, the end
// speed is free.
//
// The end fuel is the demanded fuel capped at the full-load curve, min(u_d, u_full(w_e)). A
// min is not smooth: the branch is chosen from the reference end point (the target gear's
// quasi-steady point at the start speed) and kept, either the demand (EndFuel::Demand) or the
// full-load fuel u_full(w_e) = (T_e,max(w_e) + T_fr(w_e))/(dT_i/du_f) (EndFuel::FullLoad, the
// C2 table, exact to second order); ShiftProblem checks the branch at the solution's end.
//
// EngineEnd::Free drops the engine row (nx − 2 conditions, the engine speed free at t_f): the end
// of a power-off shift, up or down (docs/model.md §15), made at the demanded fuel. In an upshift
// the fuel cannot take away more than the demand, so nothing but the converter brings the engine
// down onto its
// quasi-steady speed; while the turbine comes down to its target monotonically, the engine's
// excess e = w_e − w_e*(w_t) obeys de/dt = −k·e − (dw_e*/dw_t)·dw_t/dt with both terms keeping
// e > 0, and the point is reached only as t → ∞ (a double swap can reach it by pulling the
// turbine below its target and back: a contorted optimum). The shift then ends when the gearbox
// is in the target gear and the driveline moves rigidly (the turbine row, with the converter
// torque of the engine speed the shift ends at); the engine settles through the converter
// afterwards, which the gearbox does not control. In a power-off downshift whose turbine is pulled
// up monotonically (a single swap) the engine lags below its point and the converter draws it up
// after the shift: at the demanded fuel (none at pedal 0, the overrun cut-off), a point approached
// from below is reached only as t → ∞ too.

#include <Eigen/Core>
#include <memory>

#include "atshift/numerics/derivatives.hpp"
#include "atshift/ocp/stage_function.hpp"
#include "atshift/powertrain/powertrain_dynamics.hpp"

namespace atshift {

enum class EndFuel { Demand, FullLoad };
enum class EngineEnd { AtPoint, Free };

class QuasiSteadyEnd : public ocp::StageFunction {
 public:
  /// `slips`: the on-coming slips' rows on the inertia phase's state; `to_gear`: x_h = to_gear·x;
  /// `demand`: the demanded fuel [mg]; `reference_wheel_speed`: w_ref [rad/s] (> 0); `engine`:
  /// whether the engine row is imposed (rows in the order above, the engine row left out when Free).
  QuasiSteadyEnd(std::shared_ptr<const PowertrainDynamics> target, Eigen::MatrixXd slips, Eigen::MatrixXd to_gear,
                 double demand, EndFuel branch, double reference_wheel_speed, EngineEnd engine = EngineEnd::AtPoint);

  int nx() const override { return static_cast<int>(to_gear_.cols()); }
  int nu() const override { return 0; }
  int nh() const override { return static_cast<int>(slips_.rows()) + (engine_ == EngineEnd::AtPoint ? 3 : 2); }
  EndFuel branch() const { return branch_; }
  EngineEnd engine() const { return engine_; }
  /// The end fuel at engine speed w_e [mg], its first and second derivatives.
  Derivatives1D fuel(double w_e) const;
  std::unique_ptr<ocp::StageData> createData() const override;
  void calc(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
            const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  void calcDiff(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                const Eigen::Ref<const Eigen::VectorXd>& u) const override;
  void calcHessian(ocp::StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& u,
                   const Eigen::Ref<const Eigen::VectorXd>& weights) const override;

 private:
  struct Data;
  /// x_h, the end fuel and f_h at x into the data (values; with its Jacobian when `jacobian`).
  void evaluateGear(Data& data, const Eigen::Ref<const Eigen::VectorXd>& x, bool jacobian) const;
  std::shared_ptr<const PowertrainDynamics> target_;
  Eigen::MatrixXd slips_, to_gear_;
  double demand_;
  EndFuel branch_;
  double w_ref_;
  EngineEnd engine_;
};

}  // namespace atshift
