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
#include "atshift/simulation/phase_integrator.hpp"
#include "atshift/simulation/simulation_setup_check.hpp"

namespace atshift {
namespace {

// A slip this small relative to the largest body speed is zero: the operating point's body
// speeds satisfy the gear's constraints to round-off, not exactly.
constexpr double kZeroSlip = 1e-10;

std::string timeText(double t) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", t);
  return text;
}

using simulation_detail::kEnergies;
using simulation_detail::PhaseIntegrator;
using simulation_detail::PressureControl;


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

}  // namespace

SimulationResult simulate(const Powertrain& powertrain, const SimulationSetup& setup, const ControlHistory& controls,
                          const SimulationOptions& options) {
  if (!(options.step > 0.0 && std::isfinite(options.step)) || !(options.duration > 0.0 && std::isfinite(options.duration)))
    throw std::invalid_argument("simulate: step and duration must be positive");
  if (!(options.stick_tolerance >= 0.0 && options.stick_tolerance < 1.0))
    throw std::invalid_argument("simulate: stick_tolerance must be in [0, 1)");
  if (options.max_events_per_step < 1) throw std::invalid_argument("simulate: max_events_per_step must be at least 1");
  if (!(options.actuator_width_fraction > 0.0 && options.actuator_width_fraction <= 1.0))
    throw std::invalid_argument("simulate: actuator_width_fraction must be in (0, 1]");
  checkSimulationSetup(powertrain, setup, controls, options);
  Simulator simulator(powertrain, setup, controls, options);
  return simulator.run();
}

}  // namespace atshift
