#include "atshift/optimization/staged_shift_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "atshift/core/domain_error.hpp"

namespace atshift {
namespace {

const Shift* directShift(const Powertrain& powertrain, int from, int to) {
  for (const Shift& s : powertrain.gearTable().shifts)
    if (s.from == from && s.to == to) return &s;
  return nullptr;
}

double ratioOf(const Powertrain& powertrain, int gear) {
  for (const GearEntry& e : powertrain.gearTable().gears)
    if (e.gear == gear) return e.kinematics.ratio;
  return std::numeric_limits<double>::quiet_NaN();
}

bool contains(const std::vector<int>& v, int e) { return std::find(v.begin(), v.end(), e) != v.end(); }

ShiftProblem stageProblem(const ShiftProblem& whole, int from, int to) {
  const Powertrain& pt = whole.powertrain();
  const Shift* shift = directShift(pt, from, to);
  const Gearbox& box = pt.gearbox();
  if (!shift)
    throw DomainError("shift " + whole.label(), "gear " + box.gears[from].name + " to gear " + box.gears[to].name +
                                                    " is not a direct shift, so it cannot be a stage");
  return ShiftProblem(pt, *shift, whole.speedKmh(), whole.gradePercent(), whole.pedal());
}

/// The matrix of a linear map of states, column by column.
template <class Map>
Eigen::MatrixXd matrixOf(int rows, int cols, const Map& map) {
  Eigen::MatrixXd A(rows, cols);
  for (int j = 0; j < cols; ++j) A.col(j) = map(Eigen::VectorXd::Unit(cols, j));
  return A;
}

/// `to`'s shift state of a state x of a model whose body speeds are G·x[1..d] (a gear's or a
/// shift's): both are linear in the body speeds (PowertrainDynamics::stateFromBodySpeeds).
Eigen::MatrixXd liftInto(const PowertrainDynamics& to, const PowertrainDynamics& from) {
  const StateLayout& f = from.state();
  return matrixOf(to.nx(), from.nx(), [&](const Eigen::VectorXd& x) {
    return to.stateFromBodySpeeds(x[StateLayout::engineSpeed()], from.speedMap() * x.segment(1, f.d), x[f.torsion()],
                                  x[f.wheelSpeed()]);
  });
}

}  // namespace

std::vector<int> intermediateGears(const Powertrain& powertrain, const Shift& shift) {
  if (shift.off_going.size() < 2) return {};
  const Gearbox& box = powertrain.gearbox();
  const std::vector<int>& g = box.gears[shift.from].engaged;
  const std::vector<int>& h = box.gears[shift.to].engaged;
  const double rg = std::abs(ratioOf(powertrain, shift.from)), rh = std::abs(ratioOf(powertrain, shift.to));
  const double mean = std::sqrt(rg * rh);
  struct Candidate {
    int gear;
    std::size_t swaps;
    double distance;
  };
  std::vector<Candidate> candidates;
  for (const GearEntry& entry : powertrain.gearTable().gears) {
    const int i = entry.gear;
    if (i == shift.from || i == shift.to || !entry.forward()) continue;
    const double ri = std::abs(entry.kinematics.ratio);
    if (!(ri < std::max(rg, rh) && ri > std::min(rg, rh))) continue;
    const std::vector<int>& engaged = box.gears[i].engaged;
    bool within = true;
    for (int e : engaged) within = within && (contains(g, e) || contains(h, e));
    for (int e : shift.locked) within = within && contains(engaged, e);
    const Shift* first = directShift(powertrain, shift.from, i);
    const Shift* second = directShift(powertrain, i, shift.to);
    if (!within || !first || !second) continue;
    candidates.push_back({i, std::max(first->off_going.size(), second->off_going.size()), std::abs(std::log(ri / mean))});
  }
  std::stable_sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.swaps != b.swaps ? a.swaps < b.swaps : a.distance < b.distance;
  });
  std::vector<int> gears;
  for (const Candidate& c : candidates) gears.push_back(c.gear);
  return gears;
}

int intermediateGear(const Powertrain& powertrain, const Shift& shift) {
  const std::vector<int> gears = intermediateGears(powertrain, shift);
  return gears.empty() ? -1 : gears.front();
}

std::string swappedElements(const Gearbox& gearbox, const Shift& shift) {
  std::string text;
  for (int e : shift.off_going) text += (text.empty() ? "" : " ") + gearbox.elements[e].name;
  text += " for";
  for (int e : shift.on_coming) text += " " + gearbox.elements[e].name;
  return text;
}

StagedShiftProblem::StagedShiftProblem(const ShiftProblem& whole, int through)
    : whole_(whole),
      stages_{{stageProblem(whole, whole.shift().from, through), stageProblem(whole, through, whole.shift().to)}},
      through_(through) {
  if (stages_[1].engineEnd() != whole_.engineEnd())
    throw DomainError("shift " + label(), "its second stage would end the engine " +
                                              std::string(stages_[1].engineEnd() == EngineEnd::Free ? "free" : "at its quasi-steady point") +
                                              " where the whole shift does not");
  const PowertrainDynamics& m = whole_.model();
  // A stage of this shift: it moves only elements that the whole shift moves, and holds what the
  // whole shift holds (the gear rule of the header; a gear given by hand may break it).
  const Gearbox& box = whole_.powertrain().gearbox();
  for (std::size_t k = 0; k < 2; ++k) {
    for (int e : stages_[k].model().slipping())
      if (!contains(m.slipping(), e))
        throw DomainError("shift " + label(), "element " + box.elements[e].name + " slips in stage " + stages_[k].label() +
                                                  " but not in the shift " + whole_.label());
    for (int e : whole_.shift().locked)
      if (!contains(stages_[k].shift().locked, e))
        throw DomainError("shift " + label(), "element " + box.elements[e].name + ", held through " + whole_.label() +
                                                  ", is not held in stage " + stages_[k].label());
  }
  for (std::size_t k = 0; k < 2; ++k) to_whole_[k] = liftInto(m, stages_[k].model());
  // At the switch: the first stage's state at synchronisation into gear i's, and that lifted
  // into the second stage's coordinates (gear i is the first stage's target gear).
  switch_map_ = liftInto(stages_[1].model(), stages_[0].targetModel()) * stages_[0].toTarget();
  for (std::size_t k = 0; k < 2; ++k) {
    const PowertrainDynamics& sm = stages_[k].model();
    for (int e : sm.slipping())
      slipping_in_whole_[k].push_back(static_cast<int>(std::find(m.slipping().begin(), m.slipping().end(), e) - m.slipping().begin()));
    locked_in_stage_[k].assign(m.slipping().size(), -1);
    for (std::size_t j = 0; j < m.slipping().size(); ++j)
      for (std::size_t l = 0; l < sm.locked().size(); ++l)
        if (sm.locked()[l] == m.slipping()[j]) locked_in_stage_[k][j] = static_cast<int>(l);
  }
}

std::string StagedShiftProblem::label() const {
  const Gearbox& box = whole_.powertrain().gearbox();
  return box.gears[whole_.shift().from].name + "-" + box.gears[through_].name + "-" + box.gears[whole_.shift().to].name;
}

ocp::LinearJunction StagedShiftProblem::junction() const {
  // ShiftProblem::synchronisation's rows: the on-coming slips first, then x_gear = P·x.
  const ocp::LinearJunction sync = stages_[0].synchronisation();
  const int slips = static_cast<int>(stages_[0].shift().on_coming.size());
  const int nx1 = stages_[1].model().nx();
  ocp::LinearJunction j = ocp::endCondition(sync.A.topRows(slips), Eigen::VectorXd::Zero(slips), nx1);
  return j.append(ocp::stateMap(switch_map_, Eigen::VectorXd::Zero(nx1)));
}

ocp::MultiPhaseProblem StagedShiftProblem::minTime(const ocp::MultipleShootingOptions& first,
                                                   const ocp::MultipleShootingOptions& second,
                                                   const std::array<double, 2>& longest) const {
  ocp::OcpProblem p0 = stages_[0].ocp(ShiftObjective::MinTime, 0.0, longest[0]);
  // Its end is the switch: free, where the junction puts it (no end point, no quasi-steady end).
  p0.x_final.setConstant(std::numeric_limits<double>::quiet_NaN());
  p0.final_conditions.reset();
  p0.final_lower.resize(0);
  p0.final_upper.resize(0);
  // A stage of one pair may synchronise much faster than a whole shift (ShiftProblem::syncEnded).
  const double scale0 = std::min(stages_[0].syncScale(), stages_[0].timeScale());
  p0.t_final_lower = scale0 / ShiftProblem::kDurationRange;
  p0.t_scale = scale0;
  ocp::OcpProblem p1 = stages_[1].ocp(ShiftObjective::MinTime, 0.0, longest[1]);
  p1.x_initial.setConstant(std::numeric_limits<double>::quiet_NaN());
  ocp::MultiPhaseProblem problem;
  problem.objective_scale = p0.objective_scale;
  problem.phases.push_back({std::move(p0), first});
  problem.phases.push_back({std::move(p1), second});
  problem.junctions.push_back(junction());
  return problem;
}

std::array<ocp::GridTrajectory, 2> StagedShiftProblem::linearGuess(int intervals, const std::array<double, 2>& durations) const {
  return {stages_[0].linearGuess(intervals, durations[0]), stages_[1].linearGuess(intervals, durations[1])};
}

Eigen::VectorXd StagedShiftProblem::wholeControl(int k, const Eigen::VectorXd& u_k, const Eigen::Ref<const Eigen::VectorXd>& y_k) const {
  const std::size_t stage = static_cast<std::size_t>(k);
  const PowertrainDynamics& m = whole_.model();
  const OutputLayout& out = stages_[stage].model().outputs();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(m.nu());
  u[0] = u_k[0];
  for (std::size_t j = 0; j < slipping_in_whole_[stage].size(); ++j) u[1 + slipping_in_whole_[stage][j]] = u_k[1 + static_cast<int>(j)];
  for (std::size_t j = 0; j < locked_in_stage_[stage].size(); ++j)
    if (locked_in_stage_[stage][j] >= 0) u[1 + static_cast<int>(j)] = y_k[out.reactionTorque(locked_in_stage_[stage][j])];
  return u;
}

}  // namespace atshift
