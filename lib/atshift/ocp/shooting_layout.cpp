#include "atshift/ocp/shooting_layout.hpp"

#include <stdexcept>
#include <string>

#include "atshift/ocp/multiple_shooting.hpp"

namespace atshift::ocp {

Eigen::VectorXd ShootingLayout::pack(const GridTrajectory& t) const {
  if (t.X.rows() != nx || t.X.cols() != intervals + 1 || t.U.rows() != nu || t.U.cols() != intervals)
    throw std::invalid_argument("MultipleShooting::pack: trajectory sizes do not match the grid");
  Eigen::VectorXd w(size());
  for (int k = 0; k < intervals; ++k) {
    w.segment(stateIndex(k), nx) = t.X.col(k);
    w.segment(controlIndex(k), nu) = t.U.col(k);
  }
  w.segment(stateIndex(intervals), nx) = t.X.col(intervals);
  setDuration(w, t.t_final);
  return w;
}

void ShootingLayout::setDuration(Eigen::Ref<Eigen::VectorXd> w, double t_final) const {
  for (int k = 0; k < intervals; ++k) w[timeIndex(k)] = t_final;
}

GridTrajectory ShootingLayout::unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  GridTrajectory t;
  t.X.resize(nx, intervals + 1);
  t.U.resize(nu, intervals);
  for (int k = 0; k < intervals; ++k) {
    t.X.col(k) = w.segment(stateIndex(k), nx);
    t.U.col(k) = w.segment(controlIndex(k), nu);
  }
  t.X.col(intervals) = w.segment(stateIndex(intervals), nx);
  t.t_final = w[timeIndex()];
  return t;
}

MultiPhaseLayout::MultiPhaseLayout(std::vector<ShootingLayout> phases) : phases_(std::move(phases)) {
  offsets_.assign(1, 0);
  for (const ShootingLayout& p : phases_) offsets_.push_back(offsets_.back() + p.size());
}

Eigen::VectorXd MultiPhaseLayout::pack(const std::vector<GridTrajectory>& trajectories) const {
  if (static_cast<int>(trajectories.size()) != phaseCount())
    throw std::invalid_argument("MultiPhaseShooting::pack: " + std::to_string(trajectories.size()) +
                                " trajectories for " + std::to_string(phaseCount()) + " phases");
  Eigen::VectorXd w(size());
  for (int p = 0; p < phaseCount(); ++p) w.segment(offsets_[p], phases_[p].size()) = phases_[p].pack(trajectories[p]);
  return w;
}

std::vector<GridTrajectory> MultiPhaseLayout::unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  std::vector<GridTrajectory> t;
  t.reserve(phases_.size());
  for (int p = 0; p < phaseCount(); ++p) t.push_back(phases_[p].unpack(w.segment(offsets_[p], phases_[p].size())));
  return t;
}

}  // namespace atshift::ocp
