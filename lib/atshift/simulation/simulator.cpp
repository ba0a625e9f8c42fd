#include "atshift/simulation/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "atshift/core/interrupt.hpp"
#include "atshift/numerics/runge_kutta.hpp"
#include "atshift/numerics/units.hpp"

namespace atshift {
namespace {

constexpr int kEnergies = 6;
// A slip this small relative to the largest body speed is zero: the operating point's body
// speeds satisfy the gear's constraints to round-off, not exactly.
constexpr double kZeroSlip = 1e-10;

std::string timeText(double t) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", t);
  return text;
}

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

/// A quantity whose sign change within a step is an event.
struct Watch {
  /// Crossing: a slip reaches zero. Breakaway: a stuck element's hold exceeds its threshold.
  /// SpeedLimit: the engine reaches w_max (w_max − w_e below zero). While the limiter holds it,
  /// LimiterRelease: the holding fuel exceeds the command (the engine falls below its limit), and
  /// OverRun: the holding fuel falls below zero (the driveline drives the engine past its limit).
  enum Type { Crossing, Breakaway, SpeedLimit, LimiterRelease, OverRun } type;
  int element;  ///< -1 for the engine's watches
  int slot;  ///< in the phase's slipping list (Crossing) or locked list (Breakaway)
};

class Simulator {
 public:
  Simulator(const Powertrain& powertrain, const SimulationSetup& setup, const ControlHistory& controls,
            const SimulationOptions& options)
      : powertrain_(powertrain),
        gearbox_(powertrain.gearbox()),
        setup_(setup),
        controls_(controls),
        options_(options),
        E_(gearbox_.numElements()),
        locked_(E_, 0),
        controlled_(E_, 0),
        pending_(E_, 0),
        direction_(E_, 0.0),
        stuck_since_(E_, 0.0) {
    for (int e : setup.locked) locked_[e] = 1;
    for (int e : setup.slipping) controlled_[e] = controls.columnOf(e) >= 0;
    for (int e : setup.lock_on_sync) pending_[e] = 1;
    if (controls.pressure_commands) {
      pressure_control_.actuators.resize(static_cast<std::size_t>(E_));
      pressure_control_.fill_until.assign(static_cast<std::size_t>(E_), 0.0);
      for (int e = 0; e < E_; ++e) {
        const ShiftElement& element = gearbox_.elements[e];
        if (controls.columnOf(e) >= 0)
          pressure_control_.actuators[static_cast<std::size_t>(e)] = std::make_unique<ClutchActuatorModel>(
              *element.actuator, "shift_elements." + element.name + ".actuator", options.actuator_width_fraction);
        if (!setup.fill_until.empty()) pressure_control_.fill_until[static_cast<std::size_t>(e)] = setup.fill_until[e];
      }
    }
    recent_events_.reserve(static_cast<std::size_t>(options.max_events_per_step) + 1);
    result_.friction = options.friction;
    result_.sync_times.assign(setup.lock_on_sync.size(), std::numeric_limits<double>::quiet_NaN());
    result_.peak_locked_torque = Eigen::VectorXd::Zero(E_);
  }

  SimulationResult run() {
    start();
    double h_adaptive = options_.step;
    Eigen::VectorXd error;
    const double t_end = options_.duration;
    while (t_ < t_end * (1.0 - 1e-14)) {
      if (options_.stop_on_interrupt && interruptRequested()) {
        result_.interrupted = true;
        result_.interrupted_at = t_;
        break;
      }
      PhaseIntegrator& p = *phase_;
      if (options_.friction == FrictionLaw::Prescribed)  // a sync is a change of sign from the step's start
        for (std::size_t i = 0; i < watches_.size(); ++i)
          if (watches_[i].type == Watch::Crossing)
            direction_[watches_[i].element] = start_values_[i] > 0.0 ? 1.0 : start_values_[i] < 0.0 ? -1.0 : 0.0;
      if (error.size() != p.size()) error.resize(p.size());
      if (next_.size() != p.size()) next_.resize(p.size());
      double h;
      if (options_.integrator == Integrator::RK4) {
        // The last step takes what remains when that is a step to round-off: summed steps
        // fall a few ulps short of t_end, which would leave a sliver step and sample.
        // A step also ends at the next jump of a piecewise-constant history.
        const double stop = std::min({t_end, controls_.nextJump(t_), nextFillEnd()});
        h = stop - t_ <= options_.step * (1.0 + 1e-6) ? stop - t_ : options_.step;
        p.rk4(t_, X_, h, next_);
        ++result_.steps;
      } else {
        for (;;) {
          h = std::min({h_adaptive, options_.max_step, t_end - t_, controls_.nextJump(t_) - t_, nextFillEnd() - t_});
          p.dopri(t_, X_, h, next_, error);
          double norm = 0.0;
          for (int i = 0; i < p.energyOffset(); ++i) {  // the state and the pressures
            const double scale = options_.absolute_tolerance +
                                 options_.relative_tolerance * std::max(std::abs(X_[i]), std::abs(next_[i]));
            norm = std::max(norm, std::abs(error[i]) / scale);
          }
          // The energy quadratures too: the element dissipations and their negative parts are
          // what a replay is asked for, and min(0, p) has a kink where a slip crosses zero.
          for (int i = p.energyOffset(); i < p.size(); ++i) {
            const double scale = options_.quadrature_absolute_tolerance +
                                 options_.quadrature_relative_tolerance * std::max(std::abs(X_[i]), std::abs(next_[i]));
            norm = std::max(norm, std::abs(error[i]) / scale);
          }
          const double factor = norm == 0.0 ? 5.0 : std::min(5.0, std::max(0.2, 0.9 * std::pow(norm, -0.2)));
          if (norm <= 1.0) {
            h_adaptive = h * factor;
            ++result_.steps;
            break;
          }
          ++result_.rejected_steps;
          h_adaptive = h * factor;
          if (h_adaptive < 1e-14) throw std::runtime_error("simulate: step size underflow at t = " + timeText(t_));
        }
      }
      if (!(t_ + h > t_))  // a step below the resolution of t would never reach t_end
        throw std::runtime_error("simulate: step " + timeText(h) + " s does not advance t = " + timeText(t_) + " s");
      p.evaluate(t_ + h, next_);
      watchValues(p, end_values_);
      // The earliest event within the step.
      int event = -1;
      std::pair<double, double> event_h{h, h};
      for (std::size_t i = 0; i < watches_.size(); ++i) {
        if (!triggered(watches_[i], start_values_[i], end_values_[i])) continue;
        const std::pair<double, double> at = locate(p, h, i, error);
        if (event < 0 || at.second < event_h.second) {
          event = static_cast<int>(i);
          event_h = at;
        }
      }
      if (event < 0) {
        t_ += h;
        X_.swap(next_);
        record(t_, X_);
        std::swap(start_values_, end_values_);
        continue;
      }
      // The sample before the event is the bisection's last point short of it, where the law
      // still holds exactly (sigma·slip >= 0, |hold| within the threshold) even when a
      // zero-order-hold history jumps there; the event itself is at the first point past it.
      if (event_h.first > 0.0) {
        stepTo(p, event_h.first, next_, error);
        record(t_ + event_h.first, next_);
      }
      stepTo(p, event_h.second, next_, error);
      t_ += event_h.second;
      X_.swap(next_);
      const Watch watch = watches_[static_cast<std::size_t>(event)];
      switch (watch.type) {
        case Watch::Breakaway: breakAway(watch.element); break;
        case Watch::Crossing: reachZeroSlip(watch.element); break;
        case Watch::SpeedLimit: engageRevLimiter(); break;
        case Watch::LimiterRelease: releaseRevLimiter(); break;
        case Watch::OverRun: throw overRun();
      }
      resolveImmediateBreakaways();
      // A phase that an immediate breakaway ends at once is in `phases` but has no sample:
      // its element's hold would show above its capacity.
      record(t_, X_);
    }
    finish();
    return std::move(result_);
  }

 private:
  /// Coulomb: the stick threshold of C (see the header).
  double threshold(int e, double capacity) const {
    return capacity * (1.0 + options_.stick_tolerance) + options_.stick_tolerance * gearbox_.elements[e].capacity;
  }

  /// The watched quantity at the last evaluate(): the slip for a crossing, the threshold less
  /// |hold| for a breakaway, and for the rev limiter's watches the values of Watch's comment.
  double watchValue(const PhaseIntegrator& p, const Watch& w) const {
    switch (w.type) {
      case Watch::Crossing: return p.slip(w.slot);
      case Watch::Breakaway: return threshold(w.element, p.capacity(w.element)) - std::abs(p.reaction(w.slot));
      case Watch::SpeedLimit: return p.speedLimit() - p.engineSpeed();
      case Watch::LimiterRelease: return p.commandedFuel() - p.governedFuel();
      case Watch::OverRun: return p.governedFuel();
    }
    return 0.0;
  }
  void watchValues(const PhaseIntegrator& p, std::vector<double>& out) const {
    for (std::size_t i = 0; i < watches_.size(); ++i) out[i] = watchValue(p, watches_[i]);
  }

  /// An event between the values v0 and v1 of a watch: sigma·slip falling to zero (from
  /// exactly zero, after a breakaway or a reversal, only strictly below), or any other watch's
  /// value (a breakaway margin, the rev limiter's) falling below zero.
  bool triggered(const Watch& w, double v0, double v1) const {
    if (w.type != Watch::Crossing) return v1 < 0.0;
    const double sigma = direction_[w.element];
    return sigma * v0 > 0.0 ? sigma * v1 <= 0.0 : sigma * v1 < 0.0;
  }

  void stepTo(PhaseIntegrator& p, double h, Eigen::VectorXd& out, Eigen::VectorXd& error) {
    if (options_.integrator == Integrator::RK4) p.rk4(t_, X_, h, out);
    else p.dopri(t_, X_, h, out, error);
  }

  /// Where watch i first triggers within (0, h], by bisection on the step: the last point
  /// short of it and the first past it, at most 1e-15 s apart.
  std::pair<double, double> locate(PhaseIntegrator& p, double h, std::size_t i, Eigen::VectorXd& error) {
    const Watch& w = watches_[i];
    const double g0 = start_values_[i];
    double lo = 0.0, hi = h;
    for (int it = 0; it < 60 && hi - lo > 1e-15; ++it) {
      const double mid = 0.5 * (lo + hi);
      stepTo(p, mid, probe_, error);
      p.evaluate(t_ + mid, probe_);
      (triggered(w, g0, watchValue(p, w)) ? hi : lo) = mid;
    }
    return {lo, hi};
  }

  std::vector<int> lockedList(const std::vector<char>& mask) const {
    std::vector<int> list;
    for (int e : setup_.locked) list.push_back(e);
    for (int e : setup_.slipping) if (mask[e]) list.push_back(e);
    return list;
  }
  std::vector<int> slippingList(const std::vector<char>& mask) const {
    std::vector<int> list;
    for (int e : setup_.slipping) if (!mask[e]) list.push_back(e);
    return list;
  }

  /// The integrator of the phases with the locked set `mask`, built with its dynamics the first
  /// time only (the reduced gearbox comes factorised from the GearboxModel's cache).
  PhaseIntegrator& phaseFor(const std::vector<char>& mask) {
    for (auto& [key, integrator] : cache_)
      if (key == mask) return *integrator;
    auto integrator = std::make_unique<PhaseIntegrator>(powertrain_, lockedList(mask), slippingList(mask), controls_,
                                                        options_, direction_, engaged_,
                                                        controls_.pressure_commands ? &pressure_control_ : nullptr,
                                                        rev_limited_);
    cache_.emplace_back(mask, std::move(integrator));
    ++result_.dynamics_built;
    return *cache_.back().second;
  }

  std::string label(const std::vector<char>& mask) const {
    std::vector<int> sorted = lockedList(mask);
    std::sort(sorted.begin(), sorted.end());
    for (const Gear& gear : gearbox_.gears) {
      std::vector<int> engaged = gear.engaged;
      std::sort(engaged.begin(), engaged.end());
      if (engaged == sorted) return "gear " + gear.name;
    }
    std::string out = "slipping:";
    for (int e : slippingList(mask)) out += " " + gearbox_.elements[e].name;
    return out;
  }

  /// Moves the run to the phase of locked_ at t_, from the current body speeds.
  void enterPhase() {
    PhaseIntegrator& next = phaseFor(locked_);
    if (phase_ != nullptr) {
      PhaseIntegrator& p = *phase_;
      const int nx = p.nx();
      const Eigen::VectorXd speeds = p.model.speedMap() * X_.segment(1, p.model.state().d);
      const Eigen::VectorXd quadratures = X_.tail(p.size() - nx);
      const double w_e = X_[0], torsion = X_[p.model.state().torsion()], w_w = X_[p.model.state().wheelSpeed()];
      X_.resize(next.size());
      X_.head(next.nx()) = next.model.stateFromBodySpeeds(w_e, speeds, torsion, w_w);
      X_.tail(next.size() - next.nx()) = quadratures;
    }
    phase_ = &next;
    result_.phases.push_back({next.model.locked(), next.model.slipping(), t_, label(locked_)});
    setWatches();
  }

  /// The watches of the current phase and of the rev limiter's state, and their values at t_.
  void setWatches() {
    PhaseIntegrator& next = *phase_;
    watches_.clear();
    if (rev_limited_) {
      watches_.push_back({Watch::LimiterRelease, -1, -1});
      watches_.push_back({Watch::OverRun, -1, -1});
    } else if (options_.rev_limiter) {
      watches_.push_back({Watch::SpeedLimit, -1, -1});
    }
    for (int e : setup_.slipping) {
      const bool coulomb = options_.friction == FrictionLaw::Coulomb;
      if (locked_[e]) {
        if (coulomb && controlled_[e]) watches_.push_back({Watch::Breakaway, e, next.lockedSlot(e)});
      } else if (coulomb ? controlled_[e] != 0 : pending_[e] != 0) {
        watches_.push_back({Watch::Crossing, e, next.slippingSlot(e)});
      }
    }
    start_values_.resize(watches_.size());
    end_values_.resize(watches_.size());
    refreshStartValues();
  }

  void refreshStartValues() {
    PhaseIntegrator& p = *phase_;
    p.evaluate(t_, X_);
    watchValues(p, start_values_);
  }

  void addEvent(int e, FrictionEventKind kind, double hold, double capacity) {
    result_.events.push_back({e, kind, t_, hold, capacity});
    recent_events_.push_back(t_);
    while (!recent_events_.empty() && recent_events_.front() < t_ - options_.step)
      recent_events_.erase(recent_events_.begin());
    if (static_cast<int>(recent_events_.size()) > options_.max_events_per_step) {
      std::string names;
      for (std::size_t k = result_.events.size() - recent_events_.size(); k < result_.events.size(); ++k) {
        const std::string& name = gearbox_.elements[result_.events[k].element].name;
        if (names.find(name) == std::string::npos) names += (names.empty() ? "" : ", ") + name;
      }
      throw std::runtime_error("simulate: " + std::to_string(recent_events_.size()) + " stick-slip events of " + names +
                               " within one step (" + timeText(options_.step) + " s) up to t = " + timeText(t_) +
                               " s: the friction law chatters there; a smaller step or a larger stick tolerance may "
                               "resolve it (more than max_events_per_step = " +
                               std::to_string(options_.max_events_per_step) + ")");
    }
  }

  void breakAway(int e) {
    PhaseIntegrator& p = *phase_;
    p.evaluate(t_, X_);
    const double hold = p.reaction(p.lockedSlot(e));
    // The slip runs where the unbalanced torque drives it: opposite to the holding torque.
    direction_[e] = hold > 0.0 ? -1.0 : 1.0;
    addEvent(e, FrictionEventKind::Breakaway, hold, p.capacity(e));
    locked_[e] = 0;
    enterPhase();
  }

  void lockAtSync(int e, double hold, double capacity) {
    addEvent(e, FrictionEventKind::Stick, hold, capacity);
    stuck_since_[e] = t_;
    pending_[e] = 0;
    enterPhase();
  }

  void reachZeroSlip(int e) {
    PhaseIntegrator& p = *phase_;
    if (p.model.state().d == 1)
      throw std::runtime_error("simulate: at t = " + timeText(t_) + " s the slip of " + gearbox_.elements[e].name +
                               " reaches zero in the phase '" + result_.phases.back().label +
                               "', which has one degree of freedom left: locking it would lock the gearbox");
    engageAtSync(e);
    p.evaluate(t_, X_);
    const double given = p.given(e);
    // The holding torque in the dynamics with the element locked, at the same body speeds.
    locked_[e] = 1;
    PhaseIntegrator* with = nullptr;
    try {
      with = &phaseFor(locked_);
    } catch (const std::invalid_argument& error) {
      throw std::runtime_error("simulate: at t = " + timeText(t_) + " s the slip of " + gearbox_.elements[e].name +
                               " reaches zero but the phase with it locked is not valid: " + error.what());
    }
    const Eigen::VectorXd speeds = p.model.speedMap() * X_.segment(1, p.model.state().d);
    Eigen::VectorXd X(with->size());
    X.head(with->nx()) = with->model.stateFromBodySpeeds(X_[0], speeds, X_[p.model.state().torsion()],
                                                        X_[p.model.state().wheelSpeed()]);
    X.tail(with->size() - with->nx()) = X_.tail(p.size() - p.nx());  // pressures and quadratures
    with->evaluate(t_, X);
    const double hold = with->reaction(with->lockedSlot(e));
    if (options_.friction == FrictionLaw::Prescribed) {
      lockAtSync(e, hold, given);
      return;
    }
    const double capacity = with->capacity(e);  // what it can hold: |history|, or C(p, 0)
    if (std::abs(hold) <= threshold(e, capacity)) {
      lockAtSync(e, hold, capacity);
      return;
    }
    // It slips on through zero: the torque reverses with the slip.
    locked_[e] = 0;
    direction_[e] = -direction_[e];
    addEvent(e, FrictionEventKind::Reversal, hold, capacity);
    refreshStartValues();
  }

  /// The engine reaches its speed limit: the rev limiter holds it there (simulator.hpp, "Rev
  /// limiter"). The event's point lies past the limit by the bisection's last 1e-15 s: the speed is
  /// set to the limit.
  void engageRevLimiter() {
    X_[0] = phase_->speedLimit();
    rev_limited_ = true;
    result_.rev_limited.push_back({t_, options_.duration});
    setWatches();
    // Already at its limit with no fuel: the driveline drives the engine over it.
    if (phase_->governedFuel() < 0.0) throw overRun();
  }

  /// The load needs more fuel than the driver commands: the engine leaves its limit, falling.
  void releaseRevLimiter() {
    rev_limited_ = false;
    result_.rev_limited.back()[1] = t_;
    setWatches();
  }

  std::domain_error overRun() const {
    const double rpm = phase_->speedLimit() * kRadPerSecondToRpm;
    return std::domain_error("simulate: at t = " + timeText(t_) + " s the driveline drives the engine past its speed " +
                             "limit of " + timeText(rpm) + " rpm with the fuel cut off (an over-rev no governor can "
                             "hold; engine.speed_range_rpm)");
  }

  /// An engage_at_sync element whose slip reaches zero for the first time: its column reads the
  /// engagement's torque from now on.
  void engageAtSync(int e) {
    for (const SyncEngagement& engagement : setup_.engage_at_sync) {
      if (engagement.element != e) continue;
      const int column = controls_.columnOf(e);
      for (const auto& made : engaged_)
        if (made.first == column) return;
      engaged_.emplace_back(column, engagement.torque);
    }
  }

  /// Coulomb: a stuck element whose holding torque exceeds its capacity at t_ (after another
  /// event, or at the start) breaks away now, the largest excess first.
  void resolveImmediateBreakaways() {
    if (options_.friction != FrictionLaw::Coulomb) return;
    for (;;) {
      int worst = -1;
      for (std::size_t i = 0; i < watches_.size(); ++i)
        if (watches_[i].type == Watch::Breakaway && start_values_[i] < 0.0 &&
            (worst < 0 || start_values_[i] < start_values_[static_cast<std::size_t>(worst)]))
          worst = static_cast<int>(i);
      if (worst < 0) return;
      breakAway(watches_[static_cast<std::size_t>(worst)].element);
    }
  }

  void start() {
    const double scale = setup_.body_speeds.cwiseAbs().maxCoeff();
    for (int e : setup_.slipping) {
      const ShiftElement& element = gearbox_.elements[e];
      const double slip = element.slip(setup_.body_speeds);
      if (std::abs(slip) <= kZeroSlip * scale) engageAtSync(e);  // synchronised from the start
      if (options_.friction == FrictionLaw::Coulomb && controlled_[e] && std::abs(slip) <= kZeroSlip * scale) {
        locked_[e] = 1;  // stuck, if its holding torque fits (resolveImmediateBreakaways)
        stuck_since_[e] = 0.0;
        pending_[e] = 0;
      } else {
        direction_[e] = slip >= 0.0 ? 1.0 : -1.0;
      }
    }
    PhaseIntegrator& first = phaseFor(locked_);
    X_ = Eigen::VectorXd::Zero(first.size());
    X_.head(first.nx()) =
        first.model.stateFromBodySpeeds(setup_.engine_speed, setup_.body_speeds, setup_.torsion, setup_.wheel_speed);
    for (int e = 0; e < first.pressures(); ++e)
      if (pressure_control_.actuators[static_cast<std::size_t>(e)]) X_[first.pressureOffset() + e] = setup_.pressures[e];
    enterPhase();
    resolveImmediateBreakaways();
    record(t_, X_);
  }

  void record(double t, const Eigen::VectorXd& X) {
    PhaseIntegrator& p = *phase_;
    const int nx = p.nx();
    p.evaluate(t, X);
    const OutputLayout& y = p.model.outputs();
    const Eigen::VectorXd& v = p.data.values;
    SimulationSample s;
    s.t = t;
    s.phase = static_cast<int>(result_.phases.size()) - 1;
    s.engine_speed = X[0];
    s.torsion = X[p.model.state().torsion()];
    s.wheel_speed = X[p.model.state().wheelSpeed()];
    s.body_speeds = v.segment(nx + y.bodySpeed(0), y.n);
    s.controls = p.historyValues();
    s.fuel = p.controls()[0];
    s.rev_limited = rev_limited_;
    s.element_torques = Eigen::VectorXd::Zero(E_);
    s.element_slips = Eigen::VectorXd::Zero(E_);
    s.element_power = Eigen::VectorXd::Zero(E_);
    s.element_capacities = p.capacities();
    for (int e : setup_.locked) s.element_capacities[e] = gearbox_.elements[e].capacity;
    if (p.pressures() > 0) {
      s.pressures = Eigen::VectorXd::Constant(E_, std::numeric_limits<double>::quiet_NaN());
      for (int e = 0; e < E_; ++e)
        if (pressure_control_.actuators[static_cast<std::size_t>(e)]) s.pressures[e] = X[p.pressureOffset() + e];
    }
    for (int l = 0; l < y.L; ++l) {
      const int e = p.model.locked()[l];
      s.element_torques[e] = v[nx + y.reactionTorque(l)];
      result_.peak_locked_torque[e] = std::max(result_.peak_locked_torque[e], std::abs(s.element_torques[e]));
    }
    for (int k = 0; k < y.s; ++k) s.element_torques[p.model.slipping()[k]] = p.controls()[1 + k];
    for (int e = 0; e < E_; ++e) {
      const ShiftElement& element = gearbox_.elements[e];
      s.element_slips[e] = element.slip(s.body_speeds);
      s.element_power[e] = -s.element_torques[e] * s.element_slips[e];
    }
    s.turbine_torque = v[nx + y.turbineTorque()];
    s.pump_torque = v[nx + y.pumpTorque()];
    s.phi = v[nx + y.speedRatio()];
    s.wheel_torque = v[nx + y.wheelTorque()];
    s.acceleration = v[nx + y.acceleration()];
    s.jerk = v[nx + y.jerk()];
    s.stored_energy = p.model.storedEnergy(X.head(nx));
    const int o = p.energyOffset();
    s.energy = {X[o], X[o + 1], X[o + 2], X[o + 3], X[o + 4], X[o + 5]};
    result_.samples.push_back(std::move(s));
  }

  void finish() {
    const PhaseIntegrator& p = *phase_;
    if (rev_limited_) result_.rev_limited.back()[1] = t_;
    result_.element_dissipation = X_.segment(p.dissipationOffset(), E_);
    result_.element_negative_dissipation = X_.segment(p.negativeOffset(), E_);
    for (std::size_t k = 0; k < setup_.lock_on_sync.size(); ++k) {
      const int e = setup_.lock_on_sync[k];
      if (locked_[e]) result_.sync_times[k] = stuck_since_[e];
    }
    result_.synchronised = !setup_.lock_on_sync.empty();
    for (int e : setup_.lock_on_sync) result_.synchronised = result_.synchronised && locked_[e];
    for (int e = 0; e < E_; ++e)
      if (result_.peak_locked_torque[e] > gearbox_.elements[e].capacity) result_.capacity_exceeded.push_back(e);
  }

  /// The earliest end of a fill after t_, or +infinity: a step must not straddle one.
  double nextFillEnd() const {
    double next = std::numeric_limits<double>::infinity();
    for (double end : pressure_control_.fill_until)
      if (end > t_ * (1.0 + 1e-14) + 1e-300 && end < next) next = end;
    return next;
  }

  const Powertrain& powertrain_;
  const Gearbox& gearbox_;
  const SimulationSetup& setup_;
  const ControlHistory& controls_;
  const SimulationOptions& options_;
  const int E_;
  std::vector<char> locked_, controlled_, pending_;
  std::vector<double> direction_;  ///< per element: sigma, the slip direction (Coulomb)
  std::vector<double> stuck_since_;
  std::vector<std::pair<int, double>> engaged_;  ///< the engagements made: (history column, torque)
  bool rev_limited_ = false;  ///< the rev limiter holds the engine at its speed limit (every phase reads it)
  PressureControl pressure_control_;  ///< pressure control only (its vectors are empty otherwise)
  std::vector<std::pair<std::vector<char>, std::unique_ptr<PhaseIntegrator>>> cache_;
  PhaseIntegrator* phase_ = nullptr;
  std::vector<Watch> watches_;
  std::vector<double> start_values_, end_values_;
  std::vector<double> recent_events_;
  double t_ = 0.0;
  Eigen::VectorXd X_, next_, probe_;
  SimulationResult result_;
};

void checkSetup(const Powertrain& powertrain, const SimulationSetup& setup, const ControlHistory& controls,
                const SimulationOptions& options) {
  const int E = powertrain.gearbox().numElements();
  std::vector<int> role(E, 0);  // 1 locked, 2 slipping
  auto fail = [](const std::string& what) { throw std::invalid_argument("simulate: " + what); };
  for (int e : setup.locked) {
    if (e < 0 || e >= E || role[e] != 0) fail("locked elements must be distinct shift elements");
    role[e] = 1;
  }
  for (int e : setup.slipping) {
    if (e < 0 || e >= E || role[e] != 0) fail("slipping elements must be distinct shift elements, none of them locked");
    role[e] = 2;
  }
  for (int e : setup.lock_on_sync)
    if (e < 0 || e >= E || role[e] != 2) fail("lock_on_sync elements must be slipping elements");
  std::vector<char> engaged(E, 0);
  for (const SyncEngagement& engagement : setup.engage_at_sync) {
    const int e = engagement.element;
    const bool on_sync =
        std::find(setup.lock_on_sync.begin(), setup.lock_on_sync.end(), e) != setup.lock_on_sync.end();
    const std::string name = e >= 0 && e < E ? "'" + powertrain.gearbox().elements[e].name + "'" : std::to_string(e);
    if (!on_sync || engaged[e] || controls.columnOf(e) < 0)
      fail("engage_at_sync element " + name + ": engage_at_sync elements must be distinct lock_on_sync elements with a history column");
    if (!std::isfinite(engagement.torque)) fail("engage_at_sync element " + name + ": its engagement torque must be finite");
    engaged[e] = 1;
  }
  if (setup.body_speeds.size() != powertrain.gearbox().numBodies()) fail("body_speeds must hold every body");
  if (!(setup.engine_speed <= powertrain.engine.speedMax() * (1.0 + 1e-9)))
    fail("the start's engine speed " + timeText(setup.engine_speed * kRadPerSecondToRpm) +
         " rpm is above the engine's speed limit " + timeText(powertrain.engine.speedMax() * kRadPerSecondToRpm) + " rpm");
  if (controls.times.empty() || controls.values.rows() != static_cast<int>(controls.times.size()) ||
      controls.values.cols() != controls.columns())
    fail("the control history's values must have one row per time and one column per control");
  if (!controls.pressure_commands) return;
  const Gearbox& box = powertrain.gearbox();
  if (options.friction != FrictionLaw::Coulomb)
    fail("pressure commands need the Coulomb friction law (a friction torque is the actuator's capacity)");
  if (!setup.engage_at_sync.empty())
    fail("pressure commands have no sync-triggered engagement (its torque would be read as a pressure)");
  if (setup.pressures.size() != E) fail("pressure control: pressures must hold every element");
  if (!setup.fill_until.empty() && static_cast<int>(setup.fill_until.size()) != E)
    fail("pressure control: fill_until must be empty or hold every element");
  for (int e = 0; e < E; ++e) {
    const ShiftElement& element = box.elements[e];
    if (!setup.fill_until.empty() && !(setup.fill_until[e] >= 0.0 && std::isfinite(setup.fill_until[e])))
      fail("pressure control: the fill of " + element.name + " must end at a finite time >= 0");
    if (controls.columnOf(e) < 0) continue;
    if (!element.actuator) fail("pressure control: shift element " + element.name + " has a command but no actuator");
    const double p_max = element.actuator->max_pressure / kPascalPerBar;
    if (!(setup.pressures[e] >= 0.0 && setup.pressures[e] <= p_max * (1.0 + 1e-9)))
      fail("pressure control: the initial pressure of " + element.name + " must be within [0, " + timeText(p_max) +
           "] bar");
  }
}

}  // namespace

const char* toString(FrictionLaw law) { return law == FrictionLaw::Coulomb ? "coulomb" : "prescribed"; }

const char* toString(FrictionEventKind kind) {
  switch (kind) {
    case FrictionEventKind::Stick: return "stick";
    case FrictionEventKind::Breakaway: return "breakaway";
    case FrictionEventKind::Reversal: return "reversal";
  }
  return "?";
}

double SimulationResult::energyResidual() const {
  if (samples.empty()) return 0.0;
  const SimulationSample& last = samples.back();
  return last.energy.engine - last.energy.losses() - (last.stored_energy - samples.front().stored_energy);
}

double SimulationResult::energyResidualRelative() const {
  if (samples.empty()) return 0.0;
  const EnergyAccount& e = samples.back().energy;
  const double scale = std::max({std::abs(e.engine), std::abs(e.friction), std::abs(e.converter), std::abs(e.elements),
                                 std::abs(e.damping), std::abs(e.road),
                                 std::abs(samples.back().stored_energy - samples.front().stored_energy), 1e-300});
  return std::abs(energyResidual()) / scale;
}

Eigen::VectorXd negativeDissipation(const SimulationResult& result) { return result.element_negative_dissipation; }

SimulationResult simulate(const Powertrain& powertrain, const SimulationSetup& setup, const ControlHistory& controls,
                          const SimulationOptions& options) {
  if (!(options.step > 0.0 && std::isfinite(options.step)) || !(options.duration > 0.0 && std::isfinite(options.duration)))
    throw std::invalid_argument("simulate: step and duration must be positive");
  if (!(options.stick_tolerance >= 0.0 && options.stick_tolerance < 1.0))
    throw std::invalid_argument("simulate: stick_tolerance must be in [0, 1)");
  if (options.max_events_per_step < 1) throw std::invalid_argument("simulate: max_events_per_step must be at least 1");
  if (!(options.actuator_width_fraction > 0.0 && options.actuator_width_fraction <= 1.0))
    throw std::invalid_argument("simulate: actuator_width_fraction must be in (0, 1]");
  checkSetup(powertrain, setup, controls, options);
  Simulator simulator(powertrain, setup, controls, options);
  return simulator.run();
}

}  // namespace atshift
