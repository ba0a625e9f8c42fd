#include "atshift/optimization/infeasibility_verdict.hpp"

#include <cmath>

#include "atshift/core/format_number.hpp"

namespace atshift {
namespace {

/// The first engaged element of `gear` whose reaction at `point` exceeds its capacity, as a sentence.
std::string beyondCapacity(const Powertrain& pt, int gear, const OperatingPoint& point, const std::string& where) {
  const Gearbox& box = pt.gearbox();
  const std::vector<int>& engaged = box.gears[gear].engaged;
  for (std::size_t i = 0; i < engaged.size() && static_cast<Eigen::Index>(i) < point.reaction_torques.size(); ++i) {
    const ShiftElement& element = box.elements[engaged[i]];
    const double hold = std::abs(point.reaction_torques[static_cast<Eigen::Index>(i)]);
    if (hold > element.capacity * (1.0 + 1e-9))
      return element.name + formatMessage(" must hold %.4g N·m at ", hold) +
             pointLabel(box, gear, point.speed_kmh, point.grade_percent) + " (" + where + ")" +
             formatMessage(", its capacity is %.4g N·m", element.capacity);
  }
  return "";
}

std::string range(double lower, double upper) {
  if (lower == upper) return formatMessage("must be %.6g", lower);
  if (!std::isfinite(lower)) return formatMessage("must be at most %.6g", upper);
  if (!std::isfinite(upper)) return formatMessage("must be at least %.6g", lower);
  return formatMessage("must lie within [%.6g, %.6g]", lower, upper);
}

/// Row `entry` of the quasi-steady end's conditions (quasi_steady_end.hpp): the on-coming slips,
/// the shaft's twist rate, the engine's row (unless its end is free) and the turbine's.
std::string quasiSteadyEndRow(const ShiftProblem& problem, int entry) {
  const Gearbox& box = problem.powertrain().gearbox();
  const int on = static_cast<int>(problem.shift().on_coming.size());
  if (entry < on) return box.elements[problem.shift().on_coming[static_cast<std::size_t>(entry)]].name + "'s slip [rad/s]";
  if (entry == on) return "the drive shaft's twist rate (constant at a quasi-steady end) [rad/s]";
  if (entry == on + 1 && problem.engineEnd() == EngineEnd::AtPoint)
    return "the engine's acceleration off the driveline's rigid motion (a quasi-steady end) [rad/s²]";
  return "the turbine's acceleration off the driveline's rigid motion (a quasi-steady end) [rad/s²]";
}

}  // namespace

std::string endsBeyondCapacity(const ShiftProblem& problem) {
  const Powertrain& pt = problem.powertrain();
  const std::string start = beyondCapacity(pt, problem.shift().from, problem.start(), "the shift's start");
  if (!start.empty() || problem.pedal()) return start;
  return beyondCapacity(pt, problem.shift().to, problem.end(), "the shift's end");
}

std::string shiftStateName(const PowertrainDynamics& model, int i) {
  const StateLayout& x = model.state();
  const Gearbox& box = model.powertrain().gearbox();
  if (i == StateLayout::engineSpeed()) return "the engine speed [rad/s]";
  if (i == x.torsion()) return "the drive shaft's twist [rad]";
  if (i == x.wheelSpeed()) return "the wheel speed [rad/s]";
  if (i >= 1 && i <= x.d) return "the speed of " + box.bodies[model.coordinateBodies()[i - 1]].name + " [rad/s]";
  return "state " + std::to_string(i);
}

std::string shiftControlName(const PowertrainDynamics& model, int i) {
  if (i == StateLayout::fuel()) return "the fuel [mg]";
  const int k = i - 1;
  if (k >= 0 && k < model.state().s)
    return model.powertrain().gearbox().elements[model.slipping()[k]].name + "'s torque [N·m]";
  return "control " + std::to_string(i);
}

std::string shiftOutputName(const PowertrainDynamics& model, int index) {
  const int nx = model.nx();
  if (index < nx) return "the rate of " + shiftStateName(model, index);
  const int j = index - nx;
  const OutputLayout& y = model.outputs();
  const Gearbox& box = model.powertrain().gearbox();
  if (j < y.n) return "the speed of " + box.bodies[j].name + " [rad/s]";
  if (j == y.turbineTorque()) return "the turbine torque [N·m]";
  if (j == y.pumpTorque()) return "the pump torque [N·m]";
  if (j == y.speedRatio()) return "the converter's speed ratio phi";
  if (j == y.engineNetTorque()) return "the engine's net torque [N·m]";
  if (j == y.fullLoadMargin()) return "the engine torque above its full-load curve [N·m]";
  if (j == y.wheelTorque()) return "the drive-shaft torque [N·m]";
  for (int l = 0; l < y.L; ++l)
    if (j == y.reactionTorque(l)) return box.elements[model.locked()[l]].name + "'s reaction [N·m]";
  for (int k = 0; k < y.s; ++k) {
    const std::string& name = box.elements[model.slipping()[k]].name;
    if (j == y.slip(k)) return name + "'s slip [rad/s]";
    if (j == y.dissipatedPower(k)) return name + "'s dissipated power [W]";
  }
  if (j == y.acceleration()) return "the vehicle's acceleration [rad/s² at the wheel]";
  if (j == y.jerk()) return "the jerk [rad/s³ at the wheel]";
  for (int g = 0; g < y.m; ++g)
    if (j == y.toothForce(g)) return "gearset " + box.gearsets[static_cast<std::size_t>(g)].name + "'s tooth force";
  return "output " + std::to_string(j);
}

std::string describeViolation(const ShiftProblem& problem, const ocp::MultipleShooting& transcription,
                              const ocp::ElasticItem& item, double t_final) {
  const PowertrainDynamics& model = problem.model();
  using Meaning = ocp::MultipleShooting::Meaning;
  const Meaning m = item.is_bound ? transcription.variableMeaning(item.index) : transcription.constraintMeaning(item.index);
  std::string what;
  switch (m.kind) {
    case Meaning::State: what = shiftStateName(model, m.entry); break;
    case Meaning::Control: what = shiftControlName(model, m.entry); break;
    case Meaning::Path:
    case Meaning::InteriorNode: what = shiftOutputName(model, m.entry); break;
    case Meaning::Final:
      what = problem.pedal() ? quasiSteadyEndRow(problem, m.entry) : "end condition " + std::to_string(m.entry);
      break;
    case Meaning::Integral: what = "the jerk integral over its bound"; break;
    default: what = "row " + std::to_string(item.index); break;
  }
  const bool at_end = m.kind == Meaning::Final || (m.kind == Meaning::State && m.interval == transcription.intervals());
  const std::string when = at_end ? " at the end" : formatMessage(" at t = %.3g s", m.time_fraction * t_final);
  return what + when + " " + range(item.lower, item.upper) + formatMessage(": the least violation leaves it at %.6g", item.value);
}

}  // namespace atshift
