#include "atshift/ocp/multi_phase_shooting.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace atshift::ocp {
namespace {
std::string junctionName(std::size_t p) {
  return "junction " + std::to_string(p) + " (phase " + std::to_string(p) + " -> " + std::to_string(p + 1) + ")";
}
}  // namespace

MultiPhaseShooting::MultiPhaseShooting(MultiPhaseProblem problem)
    : junctions_(std::move(problem.junctions)),
      objective_scale_(problem.objective_scale),
      total_lower_(problem.total_duration_lower),
      total_upper_(problem.total_duration_upper) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("MultiPhaseShooting: " + what); };
  const std::size_t P = problem.phases.size();
  if (P == 0) fail("the problem has no phases");
  if (junctions_.size() != P - 1)
    fail(std::to_string(P) + " phases need " + std::to_string(P - 1) + " junctions, got " +
         std::to_string(junctions_.size()));

  // The phases' own checks, with the phase named. reserve: the MultipleShootings never move
  // after this, so phase() references stay valid for this object's lifetime.
  phases_.reserve(P);
  for (std::size_t p = 0; p < P; ++p) {
    try {
      phases_.emplace_back(std::move(problem.phases[p].problem), problem.phases[p].options);
    } catch (const std::invalid_argument& e) {
      fail("phase " + std::to_string(p) + ": " + e.what());
    }
  }
  for (std::size_t p = 0; p + 1 < P; ++p) {
    const LinearJunction& j = junctions_[p];
    const int nx = phases_[p].problem().nx(), nx_next = phases_[p + 1].problem().nx();
    const std::string name = junctionName(p);
    if (j.A.rows() != j.c.size() || j.B.rows() != j.c.size())
      fail(name + ": A, B and c must have the same number of rows (A has " + std::to_string(j.A.rows()) +
           ", B has " + std::to_string(j.B.rows()) + ", c has " + std::to_string(j.c.size()) + ")");
    if (j.A.cols() != nx)
      fail(name + ": A has " + std::to_string(j.A.cols()) + " columns, phase " + std::to_string(p) +
           " has nx = " + std::to_string(nx));
    if (j.B.cols() != nx_next)
      fail(name + ": B has " + std::to_string(j.B.cols()) + " columns, phase " + std::to_string(p + 1) +
           " has nx = " + std::to_string(nx_next));
    if (!j.A.allFinite() || !j.B.allFinite() || !j.c.allFinite()) fail(name + ": A, B and c must be finite");
  }
  if (std::isnan(total_lower_) || std::isnan(total_upper_) || total_lower_ > total_upper_ || total_upper_ <= 0.0)
    fail("the total duration's bounds must be ordered, with a positive upper bound");

  // Offsets: variables phase by phase; rows phase p, then junction p.
  var_offset_.assign(P + 1, 0);
  row_offset_.assign(P, 0);
  junction_row_.assign(P - 1, 0);
  int row = 0;
  for (std::size_t p = 0; p < P; ++p) {
    var_offset_[p + 1] = var_offset_[p] + phases_[p].numVariables();
    row_offset_[p] = row;
    row += phases_[p].numConstraints();
    if (p + 1 < P) {
      junction_row_[p] = row;
      row += junctions_[p].rows();
    }
  }
  if (problem.hasTotalDuration()) total_row_ = row++;
  m_ = row;

  // Jacobian: phase p's triplets shifted, then junction p's nonzeros (row by row: A, then B).
  jac_offset_.assign(P, 0);
  junction_jac_offset_.assign(P - 1, 0);
  for (std::size_t p = 0; p < P; ++p) {
    const MultipleShooting& ms = phases_[p];
    jac_offset_[p] = static_cast<int>(jac_rows_.size());
    for (std::size_t k = 0; k < ms.jacobianRows().size(); ++k) {
      jac_rows_.push_back(row_offset_[p] + ms.jacobianRows()[k]);
      jac_cols_.push_back(var_offset_[p] + ms.jacobianCols()[k]);
    }
    if (p + 1 == P) break;
    junction_jac_offset_[p] = static_cast<int>(jac_rows_.size());
    const LinearJunction& j = junctions_[p];
    const int end_state = var_offset_[p] + ms.stateIndex(ms.intervals());
    const int start_state = var_offset_[p + 1] + phases_[p + 1].stateIndex(0);
    for (int r = 0; r < j.rows(); ++r) {
      auto add = [&](int col, double value) {
        if (value == 0.0) return;  // structurally zero: not in the pattern
        jac_rows_.push_back(junction_row_[p] + r);
        jac_cols_.push_back(col);
        junction_entry_row_.push_back(junction_row_[p] + r);
        junction_entry_col_.push_back(col);
        junction_entry_value_.push_back(value);
      };
      for (Eigen::Index c = 0; c < j.A.cols(); ++c) add(end_state + static_cast<int>(c), j.A(r, c));
      for (Eigen::Index c = 0; c < j.B.cols(); ++c) add(start_state + static_cast<int>(c), j.B(r, c));
    }
  }

  // The total duration's row: each phase's duration copy 0, after every other triplet.
  total_jac_offset_ = static_cast<int>(jac_rows_.size());
  if (total_row_ >= 0)
    for (std::size_t p = 0; p < P; ++p) {
      jac_rows_.push_back(total_row_);
      jac_cols_.push_back(timeIndex(static_cast<int>(p)));
    }

  // Hessian: the phases' lower triangles, shifted (a shift keeps row >= col).
  hess_offset_.assign(P + 1, 0);
  for (std::size_t p = 0; p < P; ++p) {
    const MultipleShooting& ms = phases_[p];
    for (std::size_t k = 0; k < ms.hessianRows().size(); ++k) {
      hess_rows_.push_back(var_offset_[p] + ms.hessianRows()[k]);
      hess_cols_.push_back(var_offset_[p] + ms.hessianCols()[k]);
    }
    hess_offset_[p + 1] = static_cast<int>(hess_rows_.size());
  }
}

void MultiPhaseShooting::setDuration(Eigen::Ref<Eigen::VectorXd> w, int p, double T) const {
  phases_[p].setDuration(w.segment(var_offset_[p], phaseVariables(p)), T);
}

double MultiPhaseShooting::phaseStartTime(const Eigen::Ref<const Eigen::VectorXd>& w, int p) const {
  double t = 0.0;
  for (int q = 0; q < p; ++q) t += duration(w, q);
  return t;
}

Eigen::VectorXd MultiPhaseShooting::switchTimes(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  Eigen::VectorXd t(phaseCount() - 1);
  for (int p = 1; p < phaseCount(); ++p) t[p - 1] = phaseStartTime(w, p);
  return t;
}

MultiPhaseLayout MultiPhaseShooting::layout() const {
  std::vector<ShootingLayout> phases;
  for (const MultipleShooting& p : phases_) phases.push_back(p.layout());
  return MultiPhaseLayout(std::move(phases));
}

Eigen::VectorXd MultiPhaseShooting::pack(const std::vector<GridTrajectory>& trajectories) const {
  return layout().pack(trajectories);
}

std::vector<GridTrajectory> MultiPhaseShooting::unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const {
  return layout().unpack(w);
}

double MultiPhaseShooting::integralObjective(const Eigen::Ref<const Eigen::VectorXd>& w) {
  double f = phases_[0].integralObjective(w.segment(var_offset_[0], phaseVariables(0)));
  for (int p = 1; p < phaseCount(); ++p) f += phases_[p].integralObjective(w.segment(var_offset_[p], phaseVariables(p)));
  return f;
}

void MultiPhaseShooting::bounds(Eigen::Ref<Eigen::VectorXd> wl, Eigen::Ref<Eigen::VectorXd> wu,
                                Eigen::Ref<Eigen::VectorXd> gl, Eigen::Ref<Eigen::VectorXd> gu) const {
  for (int p = 0; p < phaseCount(); ++p) {
    const int n = phaseVariables(p), m = phases_[p].numConstraints();
    phases_[p].bounds(wl.segment(var_offset_[p], n), wu.segment(var_offset_[p], n), gl.segment(row_offset_[p], m),
                      gu.segment(row_offset_[p], m));
    if (p + 1 < phaseCount()) {
      gl.segment(junction_row_[p], junctions_[p].rows()) = junctions_[p].c;
      gu.segment(junction_row_[p], junctions_[p].rows()) = junctions_[p].c;
    }
  }
  if (total_row_ >= 0) {
    gl[total_row_] = total_lower_;
    gu[total_row_] = total_upper_;
  }
}

void MultiPhaseShooting::variableScale(Eigen::Ref<Eigen::VectorXd> scale) const {
  for (int p = 0; p < phaseCount(); ++p) phases_[p].variableScale(scale.segment(var_offset_[p], phaseVariables(p)));
}

double MultiPhaseShooting::objective(const Eigen::Ref<const Eigen::VectorXd>& w) {
  // Starting from phase 0's value (not from 0.0) keeps one phase bitwise equal to its MultipleShooting.
  double f = phases_[0].objective(w.segment(var_offset_[0], phaseVariables(0)));
  for (int p = 1; p < phaseCount(); ++p) f += phases_[p].objective(w.segment(var_offset_[p], phaseVariables(p)));
  return f;
}

void MultiPhaseShooting::objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> gradient) {
  // The segments partition w: every entry of the gradient is written by exactly one phase.
  for (int p = 0; p < phaseCount(); ++p) {
    const int o = var_offset_[p], n = phaseVariables(p);
    phases_[p].objectiveGradient(w.segment(o, n), gradient.segment(o, n));
  }
}

void MultiPhaseShooting::constraints(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) {
  for (int p = 0; p < phaseCount(); ++p) {
    phases_[p].constraints(w.segment(var_offset_[p], phaseVariables(p)), g.segment(row_offset_[p], phases_[p].numConstraints()));
    if (p + 1 < phaseCount()) g.segment(junction_row_[p], junctions_[p].rows()).setZero();
  }
  // Junction rows A·x^p_N + B·x^{p+1}_0, from their nonzero entries.
  for (std::size_t e = 0; e < junction_entry_value_.size(); ++e)
    g[junction_entry_row_[e]] += junction_entry_value_[e] * w[junction_entry_col_[e]];
  if (total_row_ >= 0) {
    g[total_row_] = 0.0;
    for (int p = 0; p < phaseCount(); ++p) g[total_row_] += w[timeIndex(p)];
  }
}

void MultiPhaseShooting::jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> values) {
  for (int p = 0; p < phaseCount(); ++p) {
    const int nnz = static_cast<int>(phases_[p].jacobianRows().size());
    phases_[p].jacobianValues(w.segment(var_offset_[p], phaseVariables(p)), values.segment(jac_offset_[p], nnz));
  }
  // Junction p's entries are constant; they sit between phase p's block and phase p+1's, in the
  // order of junction_entry_value_ (junction 0's, then junction 1's, ...).
  std::size_t e = 0;
  for (int p = 0; p + 1 < phaseCount(); ++p) {
    const int end = jac_offset_[p + 1];
    for (int k = junction_jac_offset_[p]; k < end; ++k) values[k] = junction_entry_value_[e++];
  }
  for (int k = total_jac_offset_; k < static_cast<int>(jac_rows_.size()); ++k) values[k] = 1.0;
}

void MultiPhaseShooting::hessianValues(const Eigen::Ref<const Eigen::VectorXd>& w, double sigma,
                                       const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> values) {
  // The junction rows are linear: their multipliers do not appear.
  for (int p = 0; p < phaseCount(); ++p)
    phases_[p].hessianValues(w.segment(var_offset_[p], phaseVariables(p)), sigma,
                             lambda.segment(row_offset_[p], phases_[p].numConstraints()),
                             values.segment(hess_offset_[p], hess_offset_[p + 1] - hess_offset_[p]));
}

}  // namespace atshift::ocp
