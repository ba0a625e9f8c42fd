#include "atshift/optimization/actuated_shift_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "atshift/ocp/stacked_conditions.hpp"
#include "atshift/ocp/state_only_rows.hpp"
#include "atshift/optimization/actuated_stage_function.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/simulation/shift_profile.hpp"

namespace atshift {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The slip sign of `element` in the torque-controlled problem (its model's slipping order).
double signOf(const ShiftProblem& shift, int element) {
  const std::vector<int>& slipping = shift.model().slipping();
  const auto it = std::find(slipping.begin(), slipping.end(), element);
  return shift.slipSigns()[static_cast<std::size_t>(it - slipping.begin())];
}

Eigen::MatrixXd blockDiagonal(const Eigen::MatrixXd& a, int identity) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(a.rows() + identity, a.cols() + identity);
  m.topLeftCorner(a.rows(), a.cols()) = a;
  m.bottomRightCorner(identity, identity).setIdentity();
  return m;
}
}  // namespace

ActuatedShiftProblem::ActuatedShiftProblem(ShiftProblem shift, double width_fraction)
    : shift_(std::move(shift)), width_fraction_(width_fraction) {
  const Powertrain& pt = shift_.powertrain();
  const Gearbox& box = pt.gearbox();
  const Shift& sh = shift_.shift();
  elements_ = sh.off_going;
  elements_.insert(elements_.end(), sh.on_coming.begin(), sh.on_coming.end());
  n_off_ = static_cast<int>(sh.off_going.size());
  for (int e : elements_)
    if (!box.elements[e].actuator)
      throw std::invalid_argument("shift " + shift_.label() + ": shift element " + box.elements[e].name +
                                  " has no actuator, so the shift cannot be made under pressure control");
  // The start under pressure control: one source with the simulator's replays.
  const SimulationSetup setup = pressureControlSetup(box, sh, shift_.start());
  for (int e : sh.on_coming) fill_time_ = std::max(fill_time_, setup.fill_until[static_cast<std::size_t>(e)]);
  for (int e : elements_) start_pressures_.push_back(setup.pressures[e]);

  const auto channels = [&](ActuatedRole off_role, ActuatedRole on_role) {
    std::vector<ActuatedChannel> c;
    for (int e : sh.off_going) c.push_back({e, off_role, off_role == ActuatedRole::Slipping ? signOf(shift_, e) : 0.0});
    for (int e : sh.on_coming) c.push_back({e, on_role, on_role == ActuatedRole::Slipping ? signOf(shift_, e) : 0.0});
    return c;
  };
  const std::vector<int>& from = box.gears[sh.from].engaged;
  const double grade = shift_.gradePercent();
  fill_ = std::make_shared<ActuatedPowertrainDynamics>(PowertrainDynamics(pt, from, {}, grade),
                                                       channels(ActuatedRole::Holding, ActuatedRole::Open), width_fraction);
  torque_ = std::make_shared<ActuatedPowertrainDynamics>(PowertrainDynamics(pt, from, sh.on_coming, grade),
                                                         channels(ActuatedRole::Holding, ActuatedRole::Slipping), width_fraction);
  inertia_ = std::make_shared<ActuatedPowertrainDynamics>(shift_.model(), channels(ActuatedRole::Slipping, ActuatedRole::Slipping),
                                                          width_fraction);
  // The target gear with the off-going elements slipping in it (their friction after the lock).
  target_ = std::make_shared<ActuatedPowertrainDynamics>(
      PowertrainDynamics(pt, box.gears[sh.to].engaged, sh.off_going, grade),
      channels(ActuatedRole::Slipping, ActuatedRole::Holding), width_fraction);

  // x_shift = P·x_gear: the shift's coordinate bodies read off gear g's speeds (w = G·q).
  const PowertrainDynamics& g = torque_->base();
  const PowertrainDynamics& s = shift_.model();
  gear_to_shift_.resize(s.nx(), g.nx());
  for (int j = 0; j < g.nx(); ++j) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(g.nx(), j);
    const Eigen::VectorXd speeds = g.speedMap() * e.segment(1, g.state().d);
    gear_to_shift_.col(j) = s.stateFromBodySpeeds(e[StateLayout::engineSpeed()], speeds, e[g.state().torsion()],
                                                  e[g.state().wheelSpeed()]);
  }
  fastest_lag_ = ocp::kInfinity;
  for (int e : elements_) fastest_lag_ = std::min(fastest_lag_, box.elements[e].actuator->time_constant);
  fastest_mode_ = std::max(shift_.fastestMode(), 1.0 / fastest_lag_);
}

double ActuatedShiftProblem::longestResolvedDuration(int steps) const {
  // The powertrain's modes by the torque-controlled problem's rule (oscillatory: stable and of the
  // right amplitude); the pressure lags are real, decaying modes, for which RK4 needs only
  // h/tau_p <= kSafeStepTimesRate.
  return std::min(shift_.longestResolvedDuration(steps), steps * ShiftProblem::kSafeStepTimesRate * fastest_lag_);
}

ocp::OcpProblem ActuatedShiftProblem::phaseProblem(const std::shared_ptr<const ActuatedPowertrainDynamics>& model,
                                                   bool filling) const {
  const ActuatedPowertrainDynamics& a = *model;
  const PowertrainDynamics& base = a.base();
  const ActuatedLayout& L = a.layout();
  const Powertrain& pt = base.powertrain();
  const int nx = a.nx(), nu = a.nu(), m = L.m;
  ocp::OcpProblem p;
  p.stage = std::make_shared<ActuatedStageFunction>(model);
  shift_.boundEngineAndFuel(p, nx, nu);  // the actuated layout keeps w_e and u_f first
  std::vector<int> own_capacity;
  p.x_scale = Eigen::VectorXd::Ones(nx);
  p.u_scale = Eigen::VectorXd::Ones(nu);
  p.u_scale[ActuatedLayout::fuel()] = pt.engine.fuelMax() / 3.0;
  for (int k = 0; k < m; ++k) {
    const ClutchActuatorModel& actuator = a.actuator(k);
    const ActuatedChannel& c = a.channels()[k];
    p.x_lower[L.pressure(k)] = 0.0;
    // While it fills, the on-coming element's pressure stays at the kiss point or below.
    const bool fills = filling && c.role == ActuatedRole::Open;
    // In bar (units.hpp).
    const double p_max = actuator.maxPressure() / kPascalPerBar;
    p.x_upper[L.pressure(k)] = fills ? actuator.returnSpringPressure() / kPascalPerBar : p_max;
    p.u_upper[L.command(k)] = p_max;
    p.x_scale[L.pressure(k)] = 0.5 * p_max;
    p.u_scale[L.command(k)] = 0.5 * p_max;
    if (c.role == ActuatedRole::Holding) own_capacity.push_back(c.element);
  }
  // The base outputs sit behind the base states and the pressures.
  p.path_constraints = powertrainLimits(base, L.baseOutput(0), own_capacity);
  for (int k = 0; k < m; ++k) {
    const ActuatedChannel& c = a.channels()[k];
    if (c.role == ActuatedRole::Holding) {
      p.path_constraints.push_back({L.channelOutput(k, 0), 0.0, ocp::kInfinity, true, false});
      p.path_constraints.push_back({L.channelOutput(k, 1), 0.0, ocp::kInfinity, true, false});
    } else if (c.role == ActuatedRole::Slipping) {
      p.path_constraints.push_back(
          slipDirection(base, L.baseOutput(0), a.baseSlippingIndex(k), c.slip_sign, a.actuator(k).maxSlipSpeed()));
    }
  }
  // The base states' typical sizes: the two ends' (ShiftProblem::stateScale), mapped into this
  // phase's coordinates where they are gear g's.
  const Eigen::VectorXd shift_scale = shift_.stateScale();
  if (base.nx() == shift_.model().nx()) {
    p.x_scale.head(base.nx()) = shift_scale;
  } else {
    const Eigen::VectorXd start = shift_.start().state.cwiseAbs();
    for (int i = 0; i < base.nx(); ++i) p.x_scale[i] = start[i] > 1e-6 ? start[i] : 1.0;
  }
  p.x_initial = Eigen::VectorXd::Constant(nx, kNaN);
  p.x_final = Eigen::VectorXd::Constant(nx, kNaN);
  p.t_scale = shift_.timeScale();
  return p;
}

Eigen::VectorXd ActuatedShiftProblem::targetState(const Eigen::VectorXd& x_inertia) const {
  return blockDiagonal(shift_.toTarget(), static_cast<int>(elements_.size())) * x_inertia;
}

Eigen::VectorXd ActuatedShiftProblem::settleCommands() const {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(1 + static_cast<Eigen::Index>(elements_.size()));
  u[0] = shift_.finalControl()[0];
  for (int k = n_off_; k < static_cast<int>(elements_.size()); ++k)
    u[1 + k] = target_->actuator(k).maxPressure() / kPascalPerBar;
  return u;
}

double ActuatedShiftProblem::settleWindow() const {
  double slowest = 0.0;
  for (int e : elements_) slowest = std::max(slowest, shift_.powertrain().gearbox().elements[e].actuator->time_constant);
  return kSettleLags * slowest;
}

Eigen::VectorXd ActuatedShiftProblem::initialState() const {
  // The gear before the shift, its elements at line pressure, the on-coming ones vented.
  Eigen::VectorXd start(torque_->nx());
  start.head(torque_->layout().nx) = shift_.start().state;
  for (int k = 0; k < static_cast<int>(elements_.size()); ++k)
    start[torque_->layout().pressure(k)] = start_pressures_[static_cast<std::size_t>(k)];
  return start;
}

int ActuatedShiftProblem::substepsFor(int intervals, int substeps, double reach) const {
  int M = substeps;
  while (M < kMaxSubsteps && longestResolvedDuration(intervals * M) < reach) ++M;
  return M;
}

ocp::MultiPhaseProblem ActuatedShiftProblem::minTime(const Grid& grid, const Reach& reach) const {
  return shiftPhases(grid, reach);
}

ocp::MultiPhaseProblem ActuatedShiftProblem::jerkPhases(const Grid& grid, const Reach& reach) const {
  ocp::MultiPhaseProblem problem = shiftPhases(grid, reach);
  // The paper's eq. 24 over the whole shift: every phase's jerk squared.
  for (int p = 0; p < phaseCount(); ++p) {
    ocp::OcpProblem& phase = problem.phases[static_cast<std::size_t>(p)].problem;
    const ActuatedPowertrainDynamics& m = phaseModel(p);
    phase.time_weight = 0.0;
    phase.integrand = {{m.layout().baseOutput(m.base().outputs().jerk()), 1.0}};
  }
  problem.objective_scale = 1.0;  // the torque-controlled min A's
  return problem;
}

ocp::MultiPhaseProblem ActuatedShiftProblem::minJerk(double duration, const Grid& grid, const Reach& reach) const {
  ocp::MultiPhaseProblem problem = jerkPhases(grid, reach);
  double shortest = 0.0, longest = 0.0;
  for (const ocp::Phase& phase : problem.phases) {
    shortest += phase.problem.t_final_lower;
    longest += phase.problem.t_final_upper;
  }
  if (!(duration >= shortest && duration <= longest))
    throw std::invalid_argument("shift " + shift_.label() + ": a min-jerk duration must be within [" +
                                std::to_string(shortest) + ", " + std::to_string(longest) +
                                "] s (the fill, the phases' shortest, and the longest that this grid's steps resolve), got " +
                                std::to_string(duration) + " s");
  // The total duration fixed and the switch times free (each phase still ends at its event).
  problem.total_duration_lower = problem.total_duration_upper = duration;
  return problem;
}

ocp::MultiPhaseProblem ActuatedShiftProblem::shiftPhases(const Grid& grid, const Reach& reach) const {
  const Gearbox& box = shift_.powertrain().gearbox();
  const int m = static_cast<int>(elements_.size());
  ocp::MultiPhaseProblem problem;
  const Eigen::VectorXd start = initialState();
  const double t_lower = shift_.durationLower(), t_upper = shift_.durationUpper();
  // A free phase's upper bound: the shift's (its time scale's) widened to the reach, and what the
  // phase's RK4 steps resolve, those raised until they resolve the reach. Without a reach, the
  // grid's own bound.
  const auto bounded = [&](ocp::OcpProblem& phase, int intervals, double phase_reach) {
    const int M = substepsFor(intervals, grid.substeps, phase_reach);
    phase.t_final_upper = std::min(std::max(t_upper, phase_reach), longestResolvedDuration(intervals * M));
    return M;
  };

  if (hasFill()) {
    ocp::OcpProblem fill = phaseProblem(fill_, true);
    fill.x_initial = start;
    fill.time_weight = 1.0;  // a constant: the objective is the whole shift's duration
    fill.t_final_lower = fill.t_final_upper = fill_time_;
    fill.t_scale = fill_time_;
    // The fill prepares the shift; the driveline does not feel it yet: the engine runs on at the
    // driver's demand (road load: the start's steady fuel), and its torque intervention begins
    // with the torque phase. (With the fuel free, the optimum cuts it during the fill and slows
    // the engine ahead of the inertia phase, a saving no controller makes before it has started
    // the shift; docs/model.md §19.)
    fill.u_lower[ActuatedLayout::fuel()] = fill.u_upper[ActuatedLayout::fuel()] = shift_.demandedFuel();
    int substeps = grid.substeps;
    while (longestResolvedDuration(grid.fill_intervals * substeps) < fill_time_) ++substeps;
    problem.phases.push_back({std::move(fill), {grid.fill_intervals, substeps}});
  }

  ocp::OcpProblem torque = phaseProblem(torque_, false);
  if (!hasFill()) torque.x_initial = start;
  // The torque phase ends when every off-going element breaks away: C + sigma·rho = 0, the
  // margin on the side its slip opens to (Holding outputs: [C − rho, C + rho]).
  {
    std::vector<int> rows;
    for (int k = 0; k < n_off_; ++k) rows.push_back(torque_->layout().channelOutput(k, signOf(shift_, elements_[k]) > 0 ? 1 : 0));
    const int nx = torque_->nx();
    torque.final_conditions = std::make_shared<ocp::StateOnlyRows>(
        torque.stage, rows, Eigen::MatrixXd::Identity(nx, nx), Eigen::VectorXd::Zero(torque_->nu()));
    torque.final_lower = torque.final_upper = Eigen::VectorXd::Zero(n_off_);
  }
  torque.time_weight = 1.0;
  // A downshift's off-going element may break away at once: the torque phase may be as short as
  // the solver can resolve.
  torque.t_final_lower = 1e-3 * t_lower;
  const int torque_substeps = bounded(torque, grid.torque_intervals, reach.torque);
  problem.phases.push_back({std::move(torque), {grid.torque_intervals, torque_substeps}});

  ocp::OcpProblem inertia = phaseProblem(inertia_, false);
  const ocp::OcpProblem reference = shift_.ocp(ShiftObjective::MinTime);
  const int nx_s = shift_.model().nx();
  inertia.x_final.head(nx_s) = reference.x_final;  // NaN with a pedal: the quasi-steady end below
  std::vector<std::shared_ptr<const ocp::StageFunction>> conditions;
  std::vector<double> lower, upper;
  const int nx_a = inertia_->nx();
  if (reference.final_conditions) {
    Eigen::MatrixXd select = Eigen::MatrixXd::Zero(nx_s, nx_a);
    select.leftCols(nx_s).setIdentity();
    std::vector<int> all(static_cast<std::size_t>(reference.final_conditions->nh()));
    std::iota(all.begin(), all.end(), 0);
    conditions.push_back(std::make_shared<ocp::StateOnlyRows>(reference.final_conditions, all, select, Eigen::VectorXd()));
    for (Eigen::Index i = 0; i < reference.final_lower.size(); ++i) {
      lower.push_back(reference.final_lower[i]);
      upper.push_back(reference.final_upper[i]);
    }
  }
  // The target gear can stay where the shift leaves it: the on-coming elements hold their
  // reactions there, the off-going ones are open.
  {
    std::vector<int> rows;
    const ActuatedLayout& T = target_->layout();
    for (int k = 0; k < m; ++k) {
      if (k < n_off_) {
        rows.push_back(T.channelOutput(k, 1));
        lower.push_back(0.0);
        upper.push_back(kReleasedTorque * box.elements[elements_[k]].capacity);
      } else {
        rows.push_back(T.channelOutput(k, 0));
        rows.push_back(T.channelOutput(k, 1));
        lower.insert(lower.end(), {0.0, 0.0});
        upper.insert(upper.end(), {ocp::kInfinity, ocp::kInfinity});
      }
    }
    const auto target_stage = std::make_shared<ActuatedStageFunction>(target_);
    conditions.push_back(std::make_shared<ocp::StateOnlyRows>(
        target_stage, rows, blockDiagonal(shift_.toTarget(), m),
        Eigen::VectorXd::Zero(target_->nu())));
  }
  inertia.final_conditions = std::make_shared<ocp::StackedConditions>(conditions);
  inertia.final_lower = Eigen::Map<const Eigen::VectorXd>(lower.data(), static_cast<Eigen::Index>(lower.size()));
  inertia.final_upper = Eigen::Map<const Eigen::VectorXd>(upper.data(), static_cast<Eigen::Index>(upper.size()));
  inertia.time_weight = 1.0;
  inertia.t_final_lower = t_lower;
  const int inertia_substeps = bounded(inertia, grid.inertia_intervals, reach.inertia);
  problem.phases.push_back({std::move(inertia), {grid.inertia_intervals, inertia_substeps}});

  if (hasFill()) problem.junctions.push_back(ocp::continuity(fill_->nx()));
  problem.junctions.push_back(ocp::stateMap(blockDiagonal(gear_to_shift_, m), Eigen::VectorXd::Zero(inertia_->nx())));
  problem.objective_scale = reference.objective_scale;
  return problem;
}

std::vector<ocp::GridTrajectory> ActuatedShiftProblem::guessFrom(const ocp::GridTrajectory& inertia, double torque_duration,
                                                                 const Grid& grid) const {
  const int m = static_cast<int>(elements_.size());
  const PowertrainDynamics& s = shift_.model();
  std::vector<ocp::GridTrajectory> guess;
  // The inertia phase: the torque-controlled states resampled, and the pressures whose friction
  // torques are its element torques (below the kiss point where a torque is zero).
  const int N = grid.inertia_intervals, N0 = static_cast<int>(inertia.U.cols());
  ocp::GridTrajectory in;
  in.t_final = inertia.t_final;
  in.X.resize(inertia_->nx(), N + 1);
  in.U.resize(inertia_->nu(), N);
  for (int k = 0; k <= N; ++k) {
    const double position = static_cast<double>(k) * N0 / N;
    const int i = std::min(static_cast<int>(position), N0 - 1);
    const double a = position - i;
    const Eigen::VectorXd x = (1.0 - a) * inertia.X.col(i) + a * inertia.X.col(i + 1);
    const Eigen::VectorXd u = inertia.U.col(std::min(i, N0 - 1));
    in.X.col(k).head(s.nx()) = x;
    for (int c = 0; c < m; ++c) {
      const ClutchActuatorModel& actuator = inertia_->actuator(c);
      const double sigma = inertia_->channels()[static_cast<std::size_t>(c)].slip_sign;
      const double tau = std::abs(u[1 + c]);  // the slipping order of the shift model: off-going, on-coming
      const double v = std::clamp(sigma * inertia_->slipGradient(c).dot(x), 0.0, actuator.maxSlipSpeed());
      const double mu = actuator.frictionCoefficient(v).value;
      const double p = tau > 1.0 ? actuator.pressureForStaticCapacity(tau * actuator.parameters().friction_mu.front() / mu)
                                 : 0.9 * actuator.returnSpringPressure();
      in.X(inertia_->layout().pressure(c), k) = std::clamp(p, 0.0, actuator.maxPressure()) / kPascalPerBar;
    }
  }
  const double h = in.t_final / N;
  for (int k = 0; k < N; ++k) {
    const int i = std::min(static_cast<int>(static_cast<double>(k) * N0 / N), N0 - 1);
    in.U(ActuatedLayout::fuel(), k) = inertia.U(StateLayout::fuel(), i);
    for (int c = 0; c < m; ++c) {
      const ClutchActuatorModel& actuator = inertia_->actuator(c);
      const int row = inertia_->layout().pressure(c);
      // The command that reaches the next node's pressure through the lag, to first order.
      const double command = in.X(row, k) + actuator.timeConstant() * (in.X(row, k + 1) - in.X(row, k)) / h;
      in.U(inertia_->layout().command(c), k) = std::clamp(command, 0.0, actuator.maxPressure() / kPascalPerBar);
    }
  }
  // Before it: the start held, each pressure answering a constant command through its lag,
  // p(t) = c + (p(0) − c)·exp(−t/tau_p), so that the guess meets the pressure dynamics. In the
  // fill the off-going elements fall to 10 % above the capacity that holds the start (ready to
  // break away) and the on-coming ones fill to their kiss point; in the torque phase every
  // pressure heads for its value at the inertia phase's start.
  const Eigen::VectorXd start = initialState();
  const auto lagged = [&](int intervals, double duration, const Eigen::VectorXd& from, const Eigen::VectorXd& command,
                          double fuel) {
    ocp::GridTrajectory g;
    g.t_final = duration;
    g.X = from.replicate(1, intervals + 1);
    g.U.resize(torque_->nu(), intervals);
    for (int k = 0; k <= intervals; ++k)
      for (int c = 0; c < m; ++c) {
        const int row = torque_->layout().pressure(c);
        const double decay = std::exp(-duration * k / intervals / torque_->actuator(c).timeConstant());
        g.X(row, k) = command[row] + (from[row] - command[row]) * decay;
      }
    for (int k = 0; k < intervals; ++k) {
      g.U(ActuatedLayout::fuel(), k) = fuel;
      for (int c = 0; c < m; ++c) g.U(torque_->layout().command(c), k) = command[torque_->layout().pressure(c)];
    }
    return g;
  };
  Eigen::VectorXd ready = start;
  {
    ActuatedPowertrainDynamicsData data = torque_->createData();
    torque_->calc(data, start, Eigen::VectorXd::Zero(torque_->nu()), TableBounds::Extend);
    for (int k = 0; k < m; ++k) {
      const ClutchActuatorModel& actuator = torque_->actuator(k);
      double pressure = actuator.returnSpringPressure();
      if (k < n_off_) {
        const ActuatedLayout& L = torque_->layout();
        const double rho = 0.5 * (data.values[L.channelOutput(k, 1)] - data.values[L.channelOutput(k, 0)]);
        if (std::abs(rho) > 1.0) pressure = std::min(actuator.pressureForStaticCapacity(1.1 * std::abs(rho)), actuator.maxPressure());
      }
      ready[torque_->layout().pressure(k)] = pressure / kPascalPerBar;
    }
  }
  Eigen::VectorXd filled = start;
  if (hasFill()) {
    guess.push_back(lagged(grid.fill_intervals, fill_time_, start, ready, shift_.demandedFuel()));
    filled.tail(m) = guess.back().X.col(grid.fill_intervals).tail(m);
  }
  Eigen::VectorXd toward = filled;
  for (int k = 0; k < m; ++k) toward[torque_->layout().pressure(k)] = in.X(inertia_->layout().pressure(k), 0);
  guess.push_back(lagged(grid.torque_intervals, torque_duration, filled, toward, in.U(ActuatedLayout::fuel(), 0)));
  guess.push_back(in);
  return guess;
}

}  // namespace atshift
