#pragma once
// The integrator of the simulator's phases (simulator.hpp), one per locked set: its dynamics
// (PowertrainDynamics), their evaluation buffers, and the RK4 and Dormand–Prince steps of the
// augmented state
//
//   X = [x; under pressure control every element's pressure [bar]; the six energies (engine,
//        friction, converter, elements, damping, road); per element ∫−tau·slip dt;
//        per element ∫min(0, −tau·slip) dt]
//
// with the friction law of the slipping elements (prescribed torques within capacity, or
// Coulomb under pressure control) and the engine's rev limiter. An implementation part of the
// simulator, in its own file for its size; the event logic is in simulator.cpp.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "atshift/numerics/runge_kutta.hpp"
#include "atshift/numerics/units.hpp"
#include "atshift/simulation/simulator.hpp"

namespace atshift::simulation_detail {

/// The energies accumulated in the augmented state (EnergyAccount's six terms).
constexpr int kEnergies = 6;

/// Pressure control's data (simulator.hpp, "Pressure control"), per element of the gearbox: the
/// actuator of each element with a history column (null for the others) and its fill's end [s].
struct PressureControl {
  std::vector<std::unique_ptr<ClutchActuatorModel>> actuators;
  std::vector<double> fill_until;
};

/// The integrator of the phases with one locked set: its dynamics (PowertrainDynamics), their
/// evaluation buffers and the RK4 and Dormand–Prince steps. The augmented state is
/// X = [x; under pressure control every element's pressure [bar]; the six energies; per element
/// ∫−tau·slip; per element ∫min(0, −tau·slip)].
class PhaseIntegrator {
 public:
  PhaseIntegrator(const Powertrain& powertrain, std::vector<int> locked, std::vector<int> slipping,
                  const ControlHistory& controls, const SimulationOptions& options, const std::vector<double>& direction,
                  const std::vector<std::pair<int, double>>& engaged, const PressureControl* pressure,
                  const bool& rev_limited)
      : model(powertrain, std::move(locked), std::move(slipping), options.grade_percent),
        data(model.createData()),
        controls_(controls),
        law_(options.friction),
        direction_(direction),
        engaged_(engaged),
        pressure_(pressure),
        rev_limited_(rev_limited),
        limiter_on_(options.rev_limiter),
        speed_limit_(powertrain.engine.speedMax()),
        fuel_gain_(powertrain.engine.indicatedTorquePerFuel() /
                   (powertrain.engine.inertia() + powertrain.torque_converter.pumpInertia())),
        elements_(powertrain.gearbox().numElements()),
        history_values_(controls.columns()),
        u_(model.nu()),
        capacity_(Eigen::VectorXd::Zero(elements_)),
        filling_(static_cast<std::size_t>(elements_), 0) {
    for (int e : model.slipping()) columns_.push_back(controls.columnOf(e));
    for (int e = 0; e < elements_; ++e) element_columns_.push_back(controls.columnOf(e));
    // A slipping element's slip s = w_first − w_second with w = G·q, q = x[1 .. d]: linear in x,
    // known before the model is evaluated (its friction torque depends on it).
    const Gearbox& box = powertrain.gearbox();
    const int d = model.state().d;
    slip_rows_ = Eigen::MatrixXd::Zero(static_cast<int>(columns_.size()), model.nx());
    for (int k = 0; k < slip_rows_.rows(); ++k) {
      const ShiftElement& element = box.elements[model.slipping()[k]];
      slip_rows_.row(k).segment(1, d) = model.speedMap().row(element.first);
      if (element.second != kHousing) slip_rows_.row(k).segment(1, d) -= model.speedMap().row(element.second);
    }
    const int n = size();
    rk4_.resize(n);
    stage_.resize(n);
    stages_.resize(n, 7);
  }

  int nx() const { return model.nx(); }
  int pressures() const { return pressure_ != nullptr ? elements_ : 0; }
  int size() const { return model.nx() + pressures() + kEnergies + 2 * elements_; }
  int pressureOffset() const { return model.nx(); }
  int energyOffset() const { return model.nx() + pressures(); }
  int dissipationOffset() const { return energyOffset() + kEnergies; }
  int negativeOffset() const { return dissipationOffset() + elements_; }

  /// Evaluates the model at (t, X) into data (values), u and the capacities; X is the augmented
  /// state (its head x, and its pressures under pressure control).
  void evaluate(double t, const Eigen::Ref<const Eigen::VectorXd>& X) {
    // Within a step of a piecewise-constant history every stage takes the step's own piece,
    // also the last stage, which lands exactly on the next jump (steps never straddle one).
    controls_.evaluate(std::isnan(control_time_) ? t : control_time_, history_values_);
    for (const auto& [column, torque] : engaged_) history_values_[column] = torque;  // engaged at their sync
    u_[0] = history_values_[0];
    const auto x = X.head(model.nx());
    // C(t) of every element with a column: the history's magnitude, or under pressure control the
    // static capacity C(p, 0) at its pressure (0 while it fills: a step never straddles a fill's
    // end, and its stages all take the step's side of it).
    const double fill_clock = std::isnan(step_middle_) ? t : step_middle_;
    for (int e = 0; e < elements_; ++e) {
      const int column = element_columns_[static_cast<std::size_t>(e)];
      if (column < 0) continue;
      if (pressure_ == nullptr) {
        capacity_[e] = std::abs(history_values_[column]);
        continue;
      }
      filling_[static_cast<std::size_t>(e)] = fill_clock < pressure_->fill_until[static_cast<std::size_t>(e)];
      capacity_[e] = filling_[static_cast<std::size_t>(e)]
                         ? 0.0
                         : actuator(e).staticCapacity(kPascalPerBar * X[pressureOffset() + e]).value;
    }
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      const int e = model.slipping()[k];
      if (columns_[k] < 0) {
        u_[1 + k] = 0.0;  // open: no torque
      } else if (law_ == FrictionLaw::Prescribed) {
        u_[1 + k] = history_values_[columns_[k]];
      } else {
        // Coulomb: the torque opposes the slip direction, at C(t); under pressure control the
        // friction coefficient is the one at the slip speed.
        if (pressure_ != nullptr && !filling_[static_cast<std::size_t>(e)]) {
          const double v = std::abs(slip_rows_.row(static_cast<int>(k)).dot(x));
          capacity_[e] = actuator(e).capacity(kPascalPerBar * X[pressureOffset() + e], v, TableBounds::Check).value;
        }
        u_[1 + k] = -direction_[e] * capacity_[e];
      }
    }
    commanded_fuel_ = u_[0];
    engine_speed_ = x[0];
    // The engine turns faster than its limit only at the stage points and probes of the step in
    // which it reaches the limit, before that event is located: the dynamics hold there (the
    // friction is a polynomial, the converter's tables are in phi), and the full-load curve, an
    // output the simulation never uses, is read from its end cubic (a file's table may end at
    // the speed limit).
    const TableBounds bounds = limiter_on_ && x[0] > speed_limit_ ? TableBounds::Extend : TableBounds::Check;
    model.calc(data, x, u_, bounds);
    if (!rev_limited_) {
      governed_fuel_ = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    // The rev limiter holds dw_e/dt = 0: f_0 = (T_i(u_f) − T_fr − T_p)/(J_e + J_tc,p) is affine in
    // u_f with the constant slope fuel_gain_, so one evaluation gives the fuel that holds it. The
    // fuel applied stays within [0, the command] (the watches end the hold where it would not).
    governed_fuel_ = u_[0] - data.values[0] / fuel_gain_;
    u_[0] = std::clamp(governed_fuel_, 0.0, commanded_fuel_);
    model.calc(data, x, u_, bounds);
  }

  /// dX/dt of the augmented state.
  void rhs(double t, const Eigen::Ref<const Eigen::VectorXd>& X, Eigen::Ref<Eigen::VectorXd> dX) {
    const int nx = model.nx();
    evaluate(t, X);
    dX.head(nx) = data.values.head(nx);
    const OutputLayout& y = model.outputs();
    const Eigen::VectorXd& v = data.values;
    const Powertrain& pt = model.powertrain();
    const double w_e = X[0], w_t = X[model.state().turbineSpeed()], w_w = X[model.state().wheelSpeed()];
    const double T_i = pt.engine.indicatedTorque(u_[0]);
    const double T_fr = T_i - v[nx + y.engineNetTorque()];
    const double rel = v[model.state().torsion()];  // w_out/gamma − w_w
    dX.tail(size() - nx).setZero();
    for (int e = 0; e < pressures(); ++e)  // the pressure lags, dp/dt = (c − p)/tau_p [bar/s]
      if (pressure_->actuators[static_cast<std::size_t>(e)])
        dX[pressureOffset() + e] = (given(e) - X[pressureOffset() + e]) / actuator(e).timeConstant();
    double element_power = 0.0;
    for (int k = 0; k < y.s; ++k) {
      const double p = v[nx + y.dissipatedPower(k)];
      const int e = model.slipping()[k];
      element_power += p;
      dX[dissipationOffset() + e] = p;
      dX[negativeOffset() + e] = std::min(0.0, p);
    }
    const double road = v[nx + y.wheelTorque()] - pt.vehicle.effectiveInertia() * v[nx + y.acceleration()];
    dX[energyOffset() + 0] = T_i * w_e;
    dX[energyOffset() + 1] = T_fr * w_e;
    dX[energyOffset() + 2] = v[nx + y.pumpTorque()] * w_e - v[nx + y.turbineTorque()] * w_t;
    dX[energyOffset() + 3] = element_power;
    dX[energyOffset() + 4] = pt.driveline.damping() * rel * rel;
    dX[energyOffset() + 5] = road * w_w;
  }

  /// Classical RK4 step of size h (numerics/runge_kutta.hpp); allocates nothing (out has the phase's size).
  void rk4(double t, const Eigen::VectorXd& X, double h, Eigen::VectorXd& out) {
    const StepScope scope(*this, t, h);
    rk4::step([this](double ts, const Eigen::VectorXd& xs, Eigen::VectorXd& dx) { rhs(ts, xs, dx); }, t, X, h, rk4_, out);
  }

  /// Dormand–Prince 5(4) step: the fifth-order solution and the error estimate.
  void dopri(double t, const Eigen::VectorXd& X, double h, Eigen::VectorXd& out, Eigen::VectorXd& error) {
    static const double c[7] = {0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1, 1};
    static const double a[7][6] = {{0},
                                   {1.0 / 5},
                                   {3.0 / 40, 9.0 / 40},
                                   {44.0 / 45, -56.0 / 15, 32.0 / 9},
                                   {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
                                   {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
                                   {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}};
    static const double b[7] = {35.0 / 384, 0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0};
    static const double bs[7] = {5179.0 / 57600, 0, 7571.0 / 16695, 393.0 / 640, -92097.0 / 339200, 187.0 / 2100, 1.0 / 40};
    const StepScope scope(*this, t, h);
    for (int i = 0; i < 7; ++i) {
      stage_ = X;
      for (int j = 0; j < i; ++j) stage_ += h * a[i][j] * stages_.col(j);
      rhs(t + c[i] * h, stage_, stages_.col(i));
    }
    out = X;
    error.setZero();
    for (int i = 0; i < 7; ++i) {
      out += h * b[i] * stages_.col(i);
      error += h * (b[i] - bs[i]) * stages_.col(i);
    }
  }

  // After evaluate():
  double slip(int slot) const { return data.values[model.nx() + model.outputs().slip(slot)]; }
  double reaction(int slot) const { return data.values[model.nx() + model.outputs().reactionTorque(slot)]; }
  /// The history's value for element e at the last evaluate() (0 without a column).
  double given(int e) const {
    const int column = element_columns_[static_cast<std::size_t>(e)];
    return column >= 0 ? history_values_[column] : 0.0;
  }
  /// C(t) of element e at the last evaluate(): with a history column, the capacity it has (its
  /// torque's magnitude if slipping under Coulomb, what it can hold if locked); 0 without one.
  double capacity(int e) const { return capacity_[e]; }
  const Eigen::VectorXd& capacities() const { return capacity_; }
  int lockedSlot(int e) const { return slotOf(model.locked(), e); }
  int slippingSlot(int e) const { return slotOf(model.slipping(), e); }

  const Eigen::VectorXd& controls() const { return u_; }  ///< as applied: u_f is the limiter's while it holds
  /// After evaluate(): the history's fuel, and while the rev limiter holds the engine the fuel that
  /// holds dw_e/dt = 0 before it is clamped to [0, the command] (NaN otherwise).
  double commandedFuel() const { return commanded_fuel_; }
  double governedFuel() const { return governed_fuel_; }
  double speedLimit() const { return speed_limit_; }
  double engineSpeed() const { return engine_speed_; }  ///< w_e at the last evaluate()
  const Eigen::VectorXd& historyValues() const { return history_values_; }

  PowertrainDynamics model;
  PowertrainDynamicsData data;

 private:
  static int slotOf(const std::vector<int>& list, int e) {
    const auto where = std::find(list.begin(), list.end(), e);
    return where == list.end() ? -1 : static_cast<int>(where - list.begin());
  }

  const ClutchActuatorModel& actuator(int e) const { return *pressure_->actuators[static_cast<std::size_t>(e)]; }

  /// Within a step, the time at which its stages read a zero-order-hold history and test the
  /// fills: the step's midpoint, so that they all take the step's own side of a jump.
  struct StepScope {
    StepScope(PhaseIntegrator& p, double t, double h) : p_(p) {
      if (p_.controls_.zero_order_hold) p_.control_time_ = t + 0.5 * h;
      p_.step_middle_ = t + 0.5 * h;
    }
    ~StepScope() {
      p_.control_time_ = std::numeric_limits<double>::quiet_NaN();
      p_.step_middle_ = std::numeric_limits<double>::quiet_NaN();
    }
    PhaseIntegrator& p_;
  };

  const ControlHistory& controls_;
  double control_time_ = std::numeric_limits<double>::quiet_NaN();
  double step_middle_ = std::numeric_limits<double>::quiet_NaN();
  FrictionLaw law_;
  const std::vector<double>& direction_;
  const std::vector<std::pair<int, double>>& engaged_;  ///< (column, torque) of the engagements made
  const PressureControl* pressure_;  ///< null under torque control
  const bool& rev_limited_;          ///< the Simulator's: the rev limiter holds the engine at its limit
  bool limiter_on_;                  ///< SimulationOptions::rev_limiter
  double speed_limit_;               ///< w_max [rad/s]
  double fuel_gain_;                 ///< d(dw_e/dt)/du_f = (dT_i/du_f)/(J_e + J_tc,p)
  double commanded_fuel_ = 0.0, governed_fuel_ = 0.0, engine_speed_ = 0.0;
  int elements_;
  std::vector<int> columns_;          ///< per slipping slot: its history column, or -1
  std::vector<int> element_columns_;  ///< per element: its history column, or -1
  Eigen::MatrixXd slip_rows_;         ///< per slipping slot: d slip/dx
  Eigen::VectorXd history_values_;
  Eigen::VectorXd u_;
  Eigen::VectorXd capacity_;          ///< per element: C(t) at the last evaluate()
  std::vector<char> filling_;         ///< per element: filling at the last evaluate()
  rk4::Workspace rk4_;
  Eigen::VectorXd stage_;  // Dormand–Prince's stage point
  Eigen::MatrixXd stages_;
};

}  // namespace atshift::simulation_detail
