#include "atshift/optimization/shift_problem.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "atshift/core/domain_error.hpp"
#include "atshift/core/format_number.hpp"
#include "atshift/powertrain/quasi_steady_point.hpp"
#include "atshift/optimization/powertrain_limits.hpp"
#include "atshift/optimization/shift_stage_function.hpp"

namespace atshift {

const char* toString(ShiftObjective objective) {
  switch (objective) {
    case ShiftObjective::MinTime: return "min-time";
    case ShiftObjective::MinJerk: return "min-jerk";
    case ShiftObjective::ZeroJerk: return "zero-jerk";
    case ShiftObjective::JerkBoundedMinTime: return "jerk-bounded-min-time";
    case ShiftObjective::JerkFloor: return "jerk-floor";
  }
  return "unknown";
}

namespace {
// The eigenvalues of df/dx of the dynamics at (x, u): its modes there.
Eigen::VectorXcd modes(const PowertrainDynamics& model, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
  PowertrainDynamicsData data = model.createData();
  model.calcDiff(data, x, u, TableBounds::Extend);
  return Eigen::EigenSolver<Eigen::MatrixXd>(data.jacobian.topLeftCorner(model.nx(), model.nx()), false).eigenvalues();
}

// The controls that make the rows `rows` of f equal rate·x (the rigid-body direction of a
// quasi-steady point, rate = a/w_w; 0 at a steady one) at x (least squares on the dynamics'
// Jacobian; the rows are affine in u). Used for the holding controls at the two ends.
Eigen::VectorXd holdingControls(const PowertrainDynamics& model, const Eigen::VectorXd& x, const Eigen::VectorXd& u_guess,
                                const std::vector<int>& rows, const std::vector<int>& fixed, double rate) {
  PowertrainDynamicsData data = model.createData();
  Eigen::VectorXd u = u_guess;
  for (int iteration = 0; iteration < 3; ++iteration) {
    model.calcDiff(data, x, u);
    std::vector<int> free;
    for (int j = 0; j < model.nu(); ++j)
      if (std::find(fixed.begin(), fixed.end(), j) == fixed.end()) free.push_back(j);
    Eigen::MatrixXd A(rows.size(), free.size());
    Eigen::VectorXd b(rows.size());
    for (std::size_t r = 0; r < rows.size(); ++r) {
      b[r] = rate * x[rows[r]] - data.values[rows[r]];
      for (std::size_t c = 0; c < free.size(); ++c) A(r, c) = data.jacobian(rows[r], model.nx() + free[c]);
    }
    const Eigen::VectorXd step = A.completeOrthogonalDecomposition().solve(b);
    for (std::size_t c = 0; c < free.size(); ++c) u[free[c]] += step[c];
  }
  return u;
}
}  // namespace

ShiftProblem::ShiftProblem(const Powertrain& powertrain, const Shift& shift, double speed_kmh, double grade_percent,
                           std::optional<double> pedal)
    : shift_(shift), speed_kmh_(speed_kmh), grade_percent_(grade_percent), pedal_(pedal) {
  model_ = std::make_shared<PowertrainDynamics>(PowertrainDynamics::inShift(powertrain, shift, grade_percent));
  if (pedal_) {
    demanded_fuel_ = pedalFuel(powertrain, *pedal_);
    start_ = quasiSteadyOperatingPoint(powertrain, shift.from, speed_kmh, demanded_fuel_, grade_percent);
    end_ = quasiSteadyOperatingPoint(powertrain, shift.to, speed_kmh, demanded_fuel_, grade_percent);
    end_fuel_ = end_.full_load ? EndFuel::FullLoad : EndFuel::Demand;
    // A power-off shift, up or down (the engine delivers no torque at the start, type()), is
    // made at the demanded fuel and ends with the gearbox in the target gear, the engine settling
    // through the converter after it (quasi_steady_end.hpp, docs/model.md §15).
    if (!powerOn()) engine_end_ = EngineEnd::Free;
  } else {
    start_ = steadyOperatingPoint(powertrain, shift.from, speed_kmh, grade_percent);
    end_ = steadyOperatingPoint(powertrain, shift.to, speed_kmh, grade_percent);
    demanded_fuel_ = start_.fuel;
  }
  const PowertrainDynamics& m = *model_;
  x_initial_ = m.stateFromBodySpeeds(start_.engine_speed, start_.body_speeds, start_.torsion, start_.wheel_speed);
  x_final_ = m.stateFromBodySpeeds(end_.engine_speed, end_.body_speeds, end_.torsion, end_.wheel_speed);

  const Gearbox& box = powertrain.gearbox();
  const int s = m.state().s;
  const int n_off = static_cast<int>(shift.off_going.size());
  // Holding controls: at the start the off-going elements carry their steady reactions and the
  // on-coming ones nothing; at the end the reverse.
  auto reactionIn = [&](const OperatingPoint& op, int gear, int element) {
    const std::vector<int>& engaged = box.gears[gear].engaged;
    for (std::size_t l = 0; l < engaged.size(); ++l)
      if (engaged[l] == element) return op.reaction_torques[l];
    return 0.0;
  };
  u_initial_ = Eigen::VectorXd::Zero(m.nu());
  u_final_ = Eigen::VectorXd::Zero(m.nu());
  u_initial_[0] = start_.fuel;
  u_final_[0] = end_.fuel;
  for (int k = 0; k < s; ++k) {
    const int e = m.slipping()[k];
    if (k < n_off) u_initial_[1 + k] = reactionIn(start_, shift.from, e);
    else u_final_[1 + k] = reactionIn(end_, shift.to, e);
  }
  std::vector<int> rows{StateLayout::engineSpeed()};
  for (int q = 0; q < m.state().d; ++q) rows.push_back(m.state().transmissionSpeed(q));
  std::vector<int> on_fixed{0}, off_fixed{0};
  for (int k = 0; k < s; ++k) (k < n_off ? off_fixed : on_fixed).push_back(1 + k);
  // solve for the off-going torques at the start, the on-coming ones at the end
  u_initial_ = holdingControls(m, x_initial_, u_initial_, rows, on_fixed, start_.wheel_acceleration / start_.wheel_speed);
  u_final_ = holdingControls(m, x_final_, u_final_, rows, off_fixed, end_.wheel_acceleration / end_.wheel_speed);

  // Slip signs: on-coming from the start, off-going from the target gear: the sign of the
  // element's slip in the gear where it slips, per unit input speed of that gear's kinematics
  // (so a slip that happens to be zero at this speed, e.g. at standstill, still has the sign the
  // shift gives it), times the sign of the input speed there.
  sigma_.resize(s);
  for (int k = 0; k < s; ++k) {
    const ShiftElement& element = box.elements[m.slipping()[k]];
    const bool off_going = k < n_off;
    const int gear = off_going ? shift.to : shift.from;
    const OperatingPoint& where = off_going ? end_ : start_;
    const double per_unit = element.slip(gearKinematics(box, box.gears[gear].engaged).body_speeds);
    if (!(std::abs(per_unit) > 1e-12))
      throw DomainError("shift " + label(), "element " + element.name + " does not slip in gear " +
                                                box.gears[gear].name + " (its two sides turn together there), so it cannot be " +
                                                (off_going ? "released" : "engaged") + " by friction in this shift");
    const double input = where.body_speeds[box.input];
    sigma_[k] = (per_unit >= 0.0) == (input >= 0.0) ? 1.0 : -1.0;
  }

  target_model_ = std::make_shared<PowertrainDynamics>(PowertrainDynamics::inGear(powertrain, shift.to, grade_percent));
  // The on-coming slips' rows (their constant state gradient) and the map to the target gear's
  // state, x_gear = P·x_shift, read off stateFromBodySpeeds, which is linear in the speeds
  // (w = G·q in the inertia phase): what synchronisation and a quasi-steady end share.
  {
    PowertrainDynamicsData data = m.createData();
    m.calcDiff(data, x_initial_, u_initial_, TableBounds::Extend);
    const int nx = m.nx();
    oncoming_slips_.resize(s - n_off, nx);
    for (int k = n_off; k < s; ++k) oncoming_slips_.row(k - n_off) = data.jacobian.row(nx + m.outputs().slip(k)).head(nx);
    const PowertrainDynamics& g = *target_model_;
    to_target_.resize(g.nx(), nx);
    for (int j = 0; j < nx; ++j) {
      const Eigen::VectorXd e = Eigen::VectorXd::Unit(nx, j);
      const Eigen::VectorXd speeds = m.speedMap() * e.segment(1, m.state().d);
      to_target_.col(j) = g.stateFromBodySpeeds(e[StateLayout::engineSpeed()], speeds, e[m.state().torsion()], e[m.state().wheelSpeed()]);
    }
  }
  // The fastest mode over the inertia phase's two ends and the target gear's steady point (the
  // settle phase of --end sync runs there); the slowest decaying mode of the target gear.
  const Eigen::VectorXcd target = modes(*target_model_, end_.state, end_.control);
  double slowest = ocp::kInfinity;
  for (const Eigen::VectorXcd& lambda : {modes(m, x_initial_, u_initial_), modes(m, x_final_, u_final_), target})
    for (Eigen::Index i = 0; i < lambda.size(); ++i) fastest_mode_ = std::max(fastest_mode_, std::abs(lambda[i]));
  for (Eigen::Index i = 0; i < target.size(); ++i)
    if (target[i].real() < -1e-9) slowest = std::min(slowest, -target[i].real());
  checkLoadLimitsAtEnds();
  time_scale_ = estimateTimeScale();
  settle_horizon_ = time_scale_;
  // The target gear settles at the pace of its slowest decaying mode (the engine and
  // converter, typically): kDurationRange of its time constants, or the shift's own range.
  settle_upper_ = std::max(durationUpper(), std::isfinite(slowest) ? kDurationRange / slowest : 0.0);
}

void ShiftProblem::checkLoadLimitsAtEnds() const {
  // A load limit below the load of the shift's own start or end point leaves no shift to find:
  // rejected as the file's error, with both numbers. (With a pedal the end is the reference end
  // at the scenario speed; the shift's own end speed is free.)
  const PowertrainDynamics& m = *model_;
  const Powertrain& pt = m.powertrain();
  const Gearbox& box = pt.gearbox();
  const OutputLayout& y = m.outputs();
  PowertrainDynamicsData data = m.createData();
  const std::string where = " of shift " + label() + " at " + formatNumber(speed_kmh_) + " km/h" +
                            (pedal_ ? ", pedal " + formatNumber(*pedal_) : std::string(", road load"));
  const struct {
    const Eigen::VectorXd& x;
    const Eigen::VectorXd& u;
    const char* name;
  } ends[2] = {{x_initial_, u_initial_, "start"}, {x_final_, u_final_, "end"}};
  for (const auto& end : ends) {
    m.calc(data, end.x, end.u, TableBounds::Extend);
    const Eigen::Ref<const Eigen::VectorXd> out = data.y(m.nx());
    const DrivelineParameters& driveline = pt.driveline.parameters();
    if (driveline.shaft_torque_limit && std::abs(out[y.wheelTorque()]) > *driveline.shaft_torque_limit)
      throw LoadLimitBelowEnd(pt.source_file, driveline.shaft_torque_limit_line, "driveline.shaft_torque_limit",
                       "the limit " + formatNumber(*driveline.shaft_torque_limit) +
                           " N*m is below the drive-shaft torque |T_w| = " + formatNumber(std::abs(out[y.wheelTorque()])) +
                           " N*m at the " + end.name + where + ": no shift could meet it; expected at least that");
    for (int j = 0; j < y.m; ++j) {
      const Gearset& set = box.gearsets[j];
      const char* unit = set.given_as_teeth ? " N*m" : " N";
      if (set.tooth_force_limit && std::abs(out[y.toothForce(j)]) > *set.tooth_force_limit)
        throw LoadLimitBelowEnd(box.source_file, set.tooth_force_limit_line, "gearsets." + set.name + ".tooth_force_limit",
                         "the limit " + formatNumber(*set.tooth_force_limit) + unit + " is below the set's tooth force |F| = " +
                             formatNumber(std::abs(out[y.toothForce(j)])) + unit + " at the " + end.name + where +
                             ": no shift could meet it; expected at least that");
    }
  }
}

double ShiftProblem::estimateTimeScale() {
  // Two time scales of the shift, from the model at the start: the inertia phase, each
  // on-coming slip closed by its element at full capacity with the off-going elements open and
  // the fuel cut; and the engine's way to its target speed at its fastest (no fuel when it must
  // slow down, full fuel when it must speed up). The larger one is the scale of the duration.
  const PowertrainDynamics& m = *model_;
  const OutputLayout& y = m.outputs();
  const int s = m.state().s, n_off = static_cast<int>(shift_.off_going.size()), nx = m.nx();
  PowertrainDynamicsData data = m.createData();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(m.nu());
  for (int k = n_off; k < s; ++k) u[1 + k] = -sigma_[k] * model_->powertrain().gearbox().elements[m.slipping()[k]].capacity;
  double scale = 0.0;
  // The slips are linear in the state: their rate is their Jacobian row times f.
  m.calcDiff(data, x_initial_, u, TableBounds::Extend);
  const Eigen::VectorXd f = data.values.head(nx);
  for (int k = n_off; k < s; ++k) {
    const double slip = data.values[nx + y.slip(k)];
    const double rate = data.jacobian.row(nx + y.slip(k)).head(nx).dot(f);
    if (slip * rate < 0.0) scale = std::max(scale, -slip / rate);
  }
  // With the engine free, at least a quarter of the period of the fastest mode (the drive
  // shaft's, typically): the start's rate sees only the turbine's inertia against the on-coming
  // capacity, far shorter than the optimum (the converter acts on the turbine too, in an upshift
  // driving the slowing turbine), and the end asks the driveline to move rigidly, which takes it
  // of that order once the slips close (the cases: benchmarks/RESULTS.md, "Cases behind the
  // model's choices", "The time scale").
  if (engine_end_ == EngineEnd::Free) scale = std::max(scale, 0.5 * M_PI / fastest_mode_);
  sync_scale_ = scale;
  // (Not when the end leaves the engine free: a power-off shift's engine settles after it.)
  const double dw_e = x_final_[StateLayout::engineSpeed()] - x_initial_[StateLayout::engineSpeed()];
  u[0] = dw_e < 0.0 ? 0.0 : model_->powertrain().engine.fuelMax();
  m.calc(data, x_initial_, u, TableBounds::Extend);
  double rate = data.values[StateLayout::engineSpeed()];
  if (dw_e > 0.0) {
    // A downshift's engine rises under a converter that the turbine unloads as the on-coming
    // elements pull it to its target speed, far sooner (the sync scale): the mean of the rates at
    // the start and with the turbine there (at the start's engine speed), when faster. At the
    // start alone a full-load start has no torque to spare, and its scale comes out an order of
    // magnitude longer than the shift (benchmarks/RESULTS.md, "The time scale").
    Eigen::VectorXd unloaded = x_final_;
    unloaded[StateLayout::engineSpeed()] = x_initial_[StateLayout::engineSpeed()];
    m.calc(data, unloaded, u, TableBounds::Extend);
    rate = std::max(rate, 0.5 * (rate + data.values[StateLayout::engineSpeed()]));
  }
  if (engine_end_ == EngineEnd::AtPoint && dw_e * rate > 0.0) scale = std::max(scale, dw_e / rate);
  // Neither moves the right way at the start (a shift the estimates cannot see into): the
  // drive shaft's period is then the only time scale at hand.
  if (!(scale > 0.0)) scale = 2.0 * M_PI / fastest_mode_;
  if (!(sync_scale_ > 0.0)) sync_scale_ = scale;
  return scale;
}

void ShiftProblem::boundEngineAndFuel(ocp::OcpProblem& p, int nx, int nu) const {
  const EngineModel& engine = model_->powertrain().engine;
  p.x_lower = Eigen::VectorXd::Constant(nx, -ocp::kInfinity);
  p.x_upper = Eigen::VectorXd::Constant(nx, ocp::kInfinity);
  p.x_lower[StateLayout::engineSpeed()] = engine.speedMin();
  p.x_upper[StateLayout::engineSpeed()] = engine.speedMax();
  p.u_lower = Eigen::VectorXd::Zero(nu);
  p.u_upper = Eigen::VectorXd::Zero(nu);
  p.u_upper[StateLayout::fuel()] = engine.fuelMax();
  // With the engine free at the end nothing would ask the fuel back to the demand: a power-off
  // shift is made at the demanded fuel (without this, the optimum fuels the engine to push the
  // coasting vehicle; docs/model.md §15).
  if (engine_end_ == EngineEnd::Free) p.u_lower[StateLayout::fuel()] = p.u_upper[StateLayout::fuel()] = demanded_fuel_;
}

ocp::OcpProblem ShiftProblem::settlePhase(ShiftObjective objective, double settle, double settle_time_weight) const {
  // The target gear, locked, from synchronisation to its steady point: fuel is the only
  // control, and every engaged element (the on-coming ones included) must hold.
  const PowertrainDynamics& g = *target_model_;
  const Powertrain& pt = model_->powertrain();
  const OutputLayout& y = g.outputs();
  const int nx = g.nx();
  ocp::OcpProblem p;
  p.stage = std::make_shared<ShiftStageFunction>(target_model_);
  boundEngineAndFuel(p, nx, 1);
  p.path_constraints = powertrainLimits(g, nx);
  for (const ocp::OutputBound& b : imposedLoadLimits(g, nx)) p.path_constraints.push_back(b);
  p.x_initial = Eigen::VectorXd::Constant(nx, std::numeric_limits<double>::quiet_NaN());
  p.x_final = end_.state;
  const bool runs_on = pedal_ && engine_end_ == EngineEnd::Free;
  if (runs_on) {
    // A power-off shift: at the demanded fuel the target gear settles only as t → ∞
    // (quasi_steady_end.hpp), so the settle phase has no end condition and a fixed horizon: it
    // shows the engine settling and what the driveline does meanwhile.
    p.x_final.setConstant(std::numeric_limits<double>::quiet_NaN());
  } else if (pedal_) {
    // The target gear settles to a quasi-steady point at a free speed: the conditions of
    // quasi_steady_end.hpp on its own state (no slip rows, the identity map).
    endAtQuasiSteadyPoint(p, Eigen::MatrixXd(0, nx), Eigen::MatrixXd::Identity(nx, nx));
  }
  if (runs_on && objective != ShiftObjective::MinJerk) {
    p.t_final_lower = p.t_final_upper = settle > 0.0 ? settle : settle_horizon_;
  } else if (objective == ShiftObjective::MinJerk) {
    // min A compares shifts over the same horizon: a fixed one (a longer settle would always
    // have less jerk).
    p.integrand = {{nx + y.jerk(), 1.0}};
    p.t_final_lower = p.t_final_upper = settle > 0.0 ? settle : settle_horizon_;
  } else {
    // min T minimises the synchronisation time; the settle phase takes what it needs, and a
    // tie-break makes that as short as it can be without trading sync time for it. (Weight 1:
    // the whole time to the steady point, the steady end reached in two stages.) The same for
    // the jerk-bounded min T, whose bound is on the inertia phase's jerk alone. (Over min A's
    // fixed horizon instead, the bounded solve can fail numerically where the free one converges:
    // benchmarks/RESULTS.md, "The front's end".)
    p.time_weight = settle_time_weight;
    p.t_final_lower = durationLower();
    p.t_final_upper = settleUpper();
  }
  p.x_scale = end_.state.cwiseAbs().cwiseMax(1e-6);
  for (int i = 0; i < nx; ++i)
    if (!(p.x_scale[i] > 1e-6)) p.x_scale[i] = 1.0;
  p.u_scale = Eigen::VectorXd::Constant(1, pt.engine.fuelMax() / 3.0);
  p.t_scale = settle_horizon_;
  return p;
}

ocp::LinearJunction ShiftProblem::synchronisation() const {
  // At the switch every on-coming slip is zero and the target gear's state takes the inertia
  // phase's: x_gear = P·x_shift.
  ocp::LinearJunction junction =
      ocp::endCondition(oncoming_slips_, Eigen::VectorXd::Zero(oncoming_slips_.rows()), target_model_->nx());
  return junction.append(ocp::stateMap(to_target_, Eigen::VectorXd::Zero(target_model_->nx())));
}

ocp::MultiPhaseProblem ShiftProblem::syncEnded(ShiftObjective objective, double duration, double longest,
                                               const ocp::MultipleShootingOptions& inertia,
                                               const ocp::MultipleShootingOptions& settle_options, double settle,
                                               double settle_time_weight, double jerk_bound) const {
  ocp::MultiPhaseProblem problem;
  ocp::OcpProblem first = ocp(objective, duration, longest, jerk_bound);
  first.x_final.setConstant(std::numeric_limits<double>::quiet_NaN());
  if (first.freeFinalTime()) {
    // Synchronisation alone can be much faster than the whole shift (the turbine is light and
    // the converter lets the engine lag): its lower bound comes from its own time scale.
    first.t_final_lower = std::min(sync_scale_, time_scale_) / kDurationRange;
    first.t_scale = std::min(sync_scale_, time_scale_);
  }
  problem.objective_scale = first.objective_scale;
  problem.phases.push_back({std::move(first), inertia});
  problem.phases.push_back({settlePhase(objective, settle, settle_time_weight), settle_options});
  problem.junctions.push_back(synchronisation());
  return problem;
}

ocp::GridTrajectory ShiftProblem::settleGuess(int intervals) const {
  ocp::GridTrajectory g;
  g.X = end_.state.replicate(1, intervals + 1);
  g.U = Eigen::MatrixXd::Constant(1, intervals, end_.fuel);
  g.t_final = settle_horizon_;
  return g;
}

double ShiftProblem::largestSafeStep(double duration) const {
  const double radians = std::max(duration, 0.0) * fastest_mode_;
  const double theta = radians > 0.0 ? std::pow(144.0 * kModeAmplitudeError / radians, 0.2) : kSafeStepTimesRate;
  return std::min(kSafeStepTimesRate, theta) / fastest_mode_;
}

double ShiftProblem::longestResolvedDuration(int steps) const {
  const double n = steps;
  const double radians = std::min(n * kSafeStepTimesRate, std::pow(std::pow(n, 5) * 144.0 * kModeAmplitudeError, 1.0 / 6.0));
  return radians / fastest_mode_;
}

Eigen::VectorXd ShiftProblem::stateScale() const {
  Eigen::VectorXd scale = x_initial_.cwiseAbs().cwiseMax(x_final_.cwiseAbs());
  for (Eigen::Index i = 0; i < scale.size(); ++i)
    if (!(scale[i] > 1e-6)) scale[i] = 1.0;
  return scale;
}

std::string ShiftProblem::endFuelProblem(const Eigen::VectorXd& x_final) const {
  if (!pedal_) return "";
  const double we = x_final[StateLayout::engineSpeed()];
  const EngineModel& engine = model_->powertrain().engine;
  const double full = engine.fullLoadFuel(we, TableBounds::Extend).value;
  const double tolerance = 1e-6 * engine.fuelMax();
  if (end_fuel_ == EndFuel::Demand && demanded_fuel_ > full + tolerance)
    return formatMessage("the end holds the demanded %.6g mg, above the full-load fuel %.6g mg at its engine speed", demanded_fuel_, full);
  if (end_fuel_ == EndFuel::FullLoad && full > demanded_fuel_ + tolerance)
    return formatMessage("the end holds the full-load fuel %.6g mg, above the demanded %.6g mg at its engine speed", full, demanded_fuel_);
  return "";
}

std::string ShiftProblem::label() const {
  const Gearbox& box = model_->powertrain().gearbox();
  return box.gears[shift_.from].name + "-" + box.gears[shift_.to].name;
}

ocp::OcpProblem ShiftProblem::ocp(ShiftObjective objective, double duration, double longest, double jerk_bound) const {
  const PowertrainDynamics& m = *model_;
  const Powertrain& pt = model_->powertrain();
  const Gearbox& box = pt.gearbox();
  const int nx = m.nx(), s = m.state().s;
  const OutputLayout& y = m.outputs();
  ocp::OcpProblem p;
  p.stage = std::make_shared<ShiftStageFunction>(model_);
  boundEngineAndFuel(p, nx, m.nu());
  std::vector<double> capacity(s);
  for (int k = 0; k < s; ++k) {
    capacity[k] = box.elements[m.slipping()[k]].capacity;
    // sigma·tau <= 0
    p.u_lower[1 + k] = sigma_[k] > 0 ? -capacity[k] : 0.0;
    p.u_upper[1 + k] = sigma_[k] > 0 ? 0.0 : capacity[k];
  }
  const int n = nx;  // offset of the outputs in h
  p.path_constraints = powertrainLimits(m, n);
  for (int k = 0; k < s; ++k) p.path_constraints.push_back(slipDirection(m, n, k, sigma_[k]));
  for (const ocp::OutputBound& b : imposedLoadLimits(m, n)) p.path_constraints.push_back(b);
  p.x_initial = x_initial_;
  p.x_final = x_final_;
  if (pedal_) {
    // A quasi-steady end at a free speed: nx − 1 final conditions instead of the fixed state.
    endAtQuasiSteadyPoint(p, oncoming_slips_, to_target_);
  }

  switch (objective) {
    case ShiftObjective::MinTime:
      p.time_weight = 1.0;
      p.t_final_lower = durationLower();
      p.t_final_upper = std::isfinite(longest) ? longest : durationUpper();
      // A shift lasts tenths of a second: scaled up, the duration's gradient weighs against the
      // constraints' as much as the dynamics do. 10 costs the sweep's runs at N = 50 about what 1
      // does and keeps the iterations flat in N where 1 does not (benchmarks/RESULTS.md, "Solver
      // settings").
      p.objective_scale = 10.0;
      break;
    case ShiftObjective::MinJerk:
      p.integrand = {{n + y.jerk(), 1.0}};
      p.t_final_lower = p.t_final_upper = duration;
      break;
    case ShiftObjective::ZeroJerk:
      p.time_weight = 1.0;
      p.t_final_lower = durationLower();
      p.t_final_upper = std::isfinite(longest) ? longest : durationUpper();
      p.interior_node_constraints = {{n + y.acceleration(), 0.0, 0.0}};
      break;
    case ShiftObjective::JerkBoundedMinTime:
      if (!(jerk_bound > 0.0 && std::isfinite(jerk_bound)))
        throw std::invalid_argument("ShiftProblem::ocp: the jerk-bounded min T needs a positive, finite jerk bound");
      // min T's duration, scaled alike; the jerk integral min A minimises, bounded.
      p.time_weight = 1.0;
      p.t_final_lower = durationLower();
      p.t_final_upper = std::isfinite(longest) ? longest : durationUpper();
      p.objective_scale = 10.0;
      p.integrand = {{n + y.jerk(), 1.0}};
      p.integral_upper = jerk_bound;
      break;
    case ShiftObjective::JerkFloor:
      p.integrand = {{n + y.jerk(), 1.0}};
      p.t_final_lower = std::max(duration, durationLower());
      p.t_final_upper = std::isfinite(longest) ? longest : durationUpper();
      break;
  }
  // Typical magnitudes: the states' sizes at the two ends, a quarter of each torque capacity.
  p.x_scale = stateScale();
  p.u_scale = Eigen::VectorXd::Ones(m.nu());
  p.u_scale[0] = pt.engine.fuelMax() / 3.0;
  for (int k = 0; k < s; ++k) p.u_scale[1 + k] = capacity[k] / 4.0;
  p.t_scale = time_scale_;
  return p;
}

void ShiftProblem::endAtQuasiSteadyPoint(ocp::OcpProblem& p, const Eigen::MatrixXd& slips, const Eigen::MatrixXd& to_gear) const {
  p.x_final.setConstant(std::numeric_limits<double>::quiet_NaN());
  p.final_conditions =
      std::make_shared<QuasiSteadyEnd>(target_model_, slips, to_gear, demanded_fuel_, end_fuel_, end_.wheel_speed, engine_end_);
  p.final_lower = p.final_upper = Eigen::VectorXd::Zero(p.final_conditions->nh());
}

int ShiftProblem::loadLimitId(const PowertrainDynamics& model, int offset, const ocp::OutputBound& bound) {
  const OutputLayout& y = model.outputs();
  return bound.index == offset + y.wheelTorque() ? 0 : 1 + (bound.index - (offset + y.toothForce(0)));
}

std::vector<ocp::OutputBound> ShiftProblem::imposedLoadLimits(const PowertrainDynamics& model, int offset) const {
  std::vector<ocp::OutputBound> imposed;
  for (const ocp::OutputBound& b : loadLimits(model, offset)) {
    const std::size_t id = static_cast<std::size_t>(loadLimitId(model, offset, b));
    if (load_rows_.empty() || (id < load_rows_.size() && load_rows_[id])) imposed.push_back(b);
  }
  return imposed;
}

ocp::OcpProblem ShiftProblem::ocpWithFreeSlipDirections(ShiftObjective objective, double duration, double longest,
                                                        double jerk_bound) const {
  ocp::OcpProblem p = ocp(objective, duration, longest, jerk_bound);
  const PowertrainDynamics& m = *model_;
  const int nx = m.nx(), s = m.state().s;
  const OutputLayout& y = m.outputs();
  const Gearbox& box = m.powertrain().gearbox();
  for (int k = 0; k < s; ++k) {
    const double capacity = box.elements[m.slipping()[k]].capacity;
    p.u_lower[1 + k] = -capacity;
    p.u_upper[1 + k] = capacity;
  }
  std::vector<ocp::OutputBound> kept;
  for (const ocp::OutputBound& b : p.path_constraints) {
    bool slip = false;
    for (int k = 0; k < s; ++k) slip = slip || b.index == nx + y.slip(k);
    if (!slip) kept.push_back(b);
  }
  for (int k = 0; k < s; ++k) kept.push_back({nx + y.dissipatedPower(k), 0.0, ocp::kInfinity});
  p.path_constraints = std::move(kept);
  return p;
}

ocp::GridTrajectory ShiftProblem::linearGuess(int intervals, double t_final) const {
  ocp::GridTrajectory g;
  g.X.resize(model_->nx(), intervals + 1);
  g.U.resize(model_->nu(), intervals);
  for (int k = 0; k <= intervals; ++k) {
    const double a = static_cast<double>(k) / intervals;
    g.X.col(k) = (1.0 - a) * x_initial_ + a * x_final_;
    // A free engine (a power-off shift) lags far behind its quasi-steady speed in a short
    // shift: the guess keeps it where it starts.
    if (engine_end_ == EngineEnd::Free) g.X(StateLayout::engineSpeed(), k) = x_initial_[StateLayout::engineSpeed()];
  }
  for (int k = 0; k < intervals; ++k) {
    const double a = (k + 0.5) / intervals;
    g.U.col(k) = (1.0 - a) * u_initial_ + a * u_final_;
  }
  g.t_final = t_final;
  return g;
}

Eigen::VectorXd ShiftProblem::shiftState(const Eigen::VectorXd& x_gear) const {
  const PowertrainDynamics& g = *target_model_;
  const Eigen::VectorXd speeds = g.speedMap() * x_gear.segment(1, g.state().d);
  return model_->stateFromBodySpeeds(x_gear[StateLayout::engineSpeed()], speeds, x_gear[g.state().torsion()],
                                     x_gear[g.state().wheelSpeed()]);
}

Eigen::VectorXd ShiftProblem::holdingTorques(const Eigen::VectorXd& x, double fuel) const {
  const PowertrainDynamics& m = *model_;
  const int nx = m.nx(), n_off = static_cast<int>(shift_.off_going.size()), n_on = m.state().s - n_off;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(m.nu());
  u[StateLayout::fuel()] = fuel;
  PowertrainDynamicsData data = m.createData();
  m.calcDiff(data, x, u, TableBounds::Extend);
  // S·(f(x, u) + B_on·tau) = 0, B_on the on-coming torques' columns of df/du.
  const Eigen::MatrixXd lhs = oncoming_slips_ * data.jacobian.block(0, nx + 1 + n_off, nx, n_on);
  const Eigen::VectorXd rhs = -oncoming_slips_ * data.f(nx);
  u.segment(1 + n_off, n_on) = lhs.fullPivLu().solve(rhs);
  return u;
}

ocp::GridTrajectory ShiftProblem::joinedAtSynchronisation(const ocp::GridTrajectory& inertia,
                                                          const ocp::GridTrajectory& settle, int intervals) const {
  const int N0 = static_cast<int>(inertia.U.cols()), N1 = static_cast<int>(settle.U.cols());
  const double T0 = inertia.t_final, T1 = settle.t_final, T = T0 + T1;
  // The joined nodes: times, states in the shift's coordinates, and each interval's controls.
  std::vector<double> times;
  std::vector<Eigen::VectorXd> states, controls;
  for (int k = 0; k <= N0; ++k) {
    times.push_back(T0 * k / N0);
    states.push_back(inertia.X.col(k));
    if (k < N0) controls.push_back(inertia.U.col(k));
  }
  for (int k = 1; k <= N1; ++k) {
    times.push_back(T0 + T1 * k / N1);
    states.push_back(shiftState(settle.X.col(k)));
    const Eigen::VectorXd start = shiftState(settle.X.col(k - 1));
    controls.push_back(holdingTorques(start, settle.U(StateLayout::fuel(), k - 1)));
  }
  ocp::GridTrajectory g;
  g.t_final = T;
  g.X.resize(model_->nx(), intervals + 1);
  g.U.resize(model_->nu(), intervals);
  std::size_t i = 0;  // times[i] <= t < times[i + 1]
  for (int k = 0; k <= intervals; ++k) {
    const double t = T * k / intervals;
    while (i + 2 < times.size() && times[i + 1] <= t) ++i;
    const double a = std::clamp((t - times[i]) / (times[i + 1] - times[i]), 0.0, 1.0);
    g.X.col(k) = (1.0 - a) * states[i] + a * states[i + 1];
  }
  // Each interval's control is the mean over it of the joined controls: the impulse of every
  // torque is kept, so that a violent inertia phase shorter than one interval still delivers
  // the speed changes it made.
  for (int k = 0; k < intervals; ++k) {
    const double a = T * k / intervals, b = T * (k + 1) / intervals;
    g.U.col(k).setZero();
    for (std::size_t j = 0; j + 1 < times.size(); ++j) {
      const double overlap = std::min(b, times[j + 1]) - std::max(a, times[j]);
      if (overlap > 0.0) g.U.col(k) += overlap / (b - a) * controls[j];
    }
  }
  return g;
}

}  // namespace atshift
