#pragma once
// Where each variable of a multiple-shooting transcription sits in w (what acados calls the
// dims): a cheap value, so that a start, a guess or an unsolved result is packed and unpacked
// without building the transcription (its stage records, Jacobian pattern and workspaces).
//
//   one phase    w = [x_0, u_0, t_0, x_1, u_1, t_1, ..., x_{N-1}, u_{N-1}, t_{N-1}, x_N]
//                (multiple_shooting.hpp: t_k is interval k's copy of the duration, nz = nx + nu + 1
//                per interval), n = N·nz + nx
//   phases       w = [w^0, w^1, ..., w^{P-1}], phase p from offset(p) = Σ_{q<p} n_q
//                (multi_phase_shooting.hpp)
// The layout depends on nx, nu and N only: not on M, the objective or the bounds.

#include <Eigen/Core>
#include <vector>

namespace atshift::ocp {

struct GridTrajectory;

/// One phase's layout of w.
struct ShootingLayout {
  int nx = 0, nu = 0, intervals = 0;

  int perInterval() const { return nx + nu + 1; }
  int size() const { return intervals * perInterval() + nx; }
  int stateIndex(int node) const { return node * perInterval(); }
  int controlIndex(int interval) const { return interval * perInterval() + nx; }
  /// Interval k's copy of the duration; copy 0 carries the objective's c_T and the bounds.
  int timeIndex(int interval = 0) const { return interval * perInterval() + nx + nu; }

  /// w of a trajectory on this grid; throws std::invalid_argument when its sizes differ.
  Eigen::VectorXd pack(const GridTrajectory& trajectory) const;
  GridTrajectory unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const;
  /// Sets every copy of the duration in w.
  void setDuration(Eigen::Ref<Eigen::VectorXd> w, double t_final) const;
};

/// The phases' layouts one after the other.
class MultiPhaseLayout {
 public:
  explicit MultiPhaseLayout(std::vector<ShootingLayout> phases);

  int phaseCount() const { return static_cast<int>(phases_.size()); }
  const ShootingLayout& phase(int p) const { return phases_[p]; }
  /// First entry of phase p's variables (p = 0..P; p = P gives the size of w).
  int offset(int p) const { return offsets_[p]; }
  int size() const { return offsets_.back(); }

  /// One trajectory per phase; throws std::invalid_argument when their number or sizes differ.
  Eigen::VectorXd pack(const std::vector<GridTrajectory>& trajectories) const;
  std::vector<GridTrajectory> unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const;

 private:
  std::vector<ShootingLayout> phases_;
  std::vector<int> offsets_;
};

}  // namespace atshift::ocp
