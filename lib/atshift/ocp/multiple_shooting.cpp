#include "atshift/ocp/multiple_shooting.hpp"

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "atshift/core/debug_check.hpp"
#include "atshift/numerics/runge_kutta.hpp"

namespace atshift::ocp {
namespace {
// Classical RK4 (numerics/runge_kutta.hpp): stage i is evaluated at Y_s + h·a_i·K_{i-1} (a_0 = 0);
// weights b_i.
constexpr const double (&kA)[4] = rk4::kStageOffset;
constexpr const double (&kB)[4] = rk4::kWeight;
}  // namespace

MultipleShooting::MultipleShooting(OcpProblem problem, const MultipleShootingOptions& options)
    : problem_(std::move(problem)), N_(options.intervals), M_(options.substeps) {
  if (!problem_.stage) throw std::invalid_argument("MultipleShooting: the problem has no stage function");
  if (N_ < 1 || M_ < 1) throw std::invalid_argument("MultipleShooting: intervals and substeps must be >= 1");
  nx_ = problem_.nx();
  nu_ = problem_.nu();
  nh_ = problem_.stage->nh();
  nz_ = nx_ + nu_ + 1;
  auto require = [&](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("MultipleShooting: ") + what);
  };
  require(problem_.x_lower.size() == nx_ && problem_.x_upper.size() == nx_, "x bounds must have nx entries");
  require(problem_.u_lower.size() == nu_ && problem_.u_upper.size() == nu_, "u bounds must have nu entries");
  require(problem_.x_initial.size() == nx_ && problem_.x_final.size() == nx_, "x_initial/x_final must have nx entries");
  for (const auto* list : {&problem_.path_constraints, &problem_.interior_node_constraints})
    for (const OutputBound& b : *list) require(b.index >= 0 && b.index < nh_, "constraint index outside h");
  for (const OutputBound& b : problem_.path_constraints) require(b.scale > 0.0 && std::isfinite(b.scale), "a path constraint's scale must be positive");
  for (const OutputBound& b : problem_.interior_node_constraints) require(b.scale == 1.0, "interior node constraints are not scaled");
  for (const SquaredOutput& s : problem_.integrand) require(s.index >= 0 && s.index < nh_, "integrand index outside h");
  require(!problem_.integralConstrained() || (problem_.integral_upper > 0.0 && !problem_.integrand.empty()),
          "a bounded integral needs an integrand and a positive bound");
  if (problem_.x_scale.size() == 0) problem_.x_scale = Eigen::VectorXd::Ones(nx_);
  if (problem_.u_scale.size() == 0) problem_.u_scale = Eigen::VectorXd::Ones(nu_);

  np_ = static_cast<int>(problem_.path_constraints.size());
  for (int j = 0; j < np_; ++j) {
    end_path_all_.push_back(j);
    if (!problem_.path_constraints[j].state_only) end_path_control_.push_back(j);
    else if (problem_.path_constraints[j].between_nodes) stage_path_.push_back(j);
  }
  ni_ = static_cast<int>(problem_.interior_node_constraints.size());
  nc_ = static_cast<int>(stage_path_.size());
  interval_row_.resize(N_);
  int row = 0;
  for (int k = 0; k < N_; ++k) {
    interval_row_[k] = row;
    row += nx_ + linkRows(k) + np_ + static_cast<int>(endPath(k).size()) + (k >= 1 ? ni_ : 0) + innerPoints() * nc_;
  }
  final_row_ = row;
  if (problem_.final_conditions) {
    const StageFunction& e = *problem_.final_conditions;
    nf_ = e.nh();
    require(e.nx() == nx_ && e.nu() == 0, "the final conditions must be a function of the nx states and no control");
    require(problem_.final_lower.size() == nf_ && problem_.final_upper.size() == nf_,
            "final_lower/final_upper must have one entry per final condition");
    final_data_ = e.createData();
  }
  m_ = row + nf_ + (problem_.integralConstrained() ? 1 : 0);
  n_ = N_ * nz_ + nx_;

  stage_data_ = problem_.stage->createData();
  // A constraint declared state_only must have no u columns: checked once, at a generic point
  // (the typical magnitudes, perturbed so that no entry sits on a special value such as 0).
  if (end_path_control_.size() < end_path_all_.size()) {
    const Eigen::VectorXd x = problem_.x_scale.cwiseProduct(Eigen::VectorXd::LinSpaced(nx_, 0.9, 1.1));
    const Eigen::VectorXd u = problem_.u_scale.cwiseProduct(Eigen::VectorXd::LinSpaced(nu_, 0.3, 0.7));
    problem_.stage->calcDiff(*stage_data_, x, u);
    for (const OutputBound& b : problem_.path_constraints)
      require(!b.state_only || stage_data_->jacobian.row(b.index).tail(nu_).isZero(0.0),
              "a path constraint declared state_only depends on the control");
  }
  const int ny = nx_ + 1;
  StageRecord blank{Eigen::VectorXd::Zero(nx_),        Eigen::MatrixXd::Zero(nx_, nz_),
                    Eigen::VectorXd::Zero(ny),         Eigen::MatrixXd::Zero(ny, nz_),
                    Eigen::MatrixXd::Zero(ny, nx_ + nu_), Eigen::VectorXd::Zero(nh_),
                    Eigen::MatrixXd::Zero(nc_, nx_)};
  stages_.assign(static_cast<std::size_t>(N_) * M_ * 4, blank);
  NodeRecord node{Eigen::VectorXd::Zero(nh_), Eigen::MatrixXd::Zero(nh_, nx_ + nu_)};
  start_jacobians_.assign(N_, Eigen::MatrixXd::Zero(nh_, nx_ + nu_));
  end_nodes_.assign(N_, node);
  F_ = Eigen::MatrixXd::Zero(nx_, N_);
  SF_ = Eigen::MatrixXd::Zero(ny, static_cast<Eigen::Index>(N_) * nz_);
  q_ = Eigen::VectorXd::Zero(N_);
  weights_ = Eigen::VectorXd::Zero(nh_);
  start_weights_ = Eigen::VectorXd::Zero(nh_);
  stage_weights_ = Eigen::VectorXd::Zero(nc_ * innerPoints());
  Y_ = Eigen::VectorXd::Zero(ny);
  x_scratch_ = Eigen::VectorXd::Zero(nx_);
  SY_ = Eigen::MatrixXd::Zero(ny, nz_);
  H_local_ = Eigen::MatrixXd::Zero(nz_, nz_);
  H_node_ = Eigen::MatrixXd::Zero(nx_ + nu_, nx_ + nu_);
  H_stage_ = Eigen::MatrixXd::Zero(nx_ + nu_, nx_ + nu_);
  Kbar_.assign(4, Eigen::VectorXd::Zero(ny));
  Xbar_.assign(4, Eigen::VectorXd::Zero(nx_ + nu_));
  dKbar_.assign(4, Eigen::MatrixXd::Zero(ny, nz_));
  dXbar_.assign(4, Eigen::MatrixXd::Zero(nx_ + nu_, nz_));
  dZ_ = Eigen::MatrixXd::Zero(nx_ + nu_, nz_);
  buildPatterns();
}

void MultipleShooting::buildPatterns() {
  auto dense = [&](int row0, int rows, int col0, int cols) {
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        jac_rows_.push_back(row0 + r);
        jac_cols_.push_back(col0 + c);
      }
  };
  for (int k = 0; k < N_; ++k) {
    const int row = interval_row_[k];
    dense(row, nx_, stateIndex(k), nz_);         // dF/d(x_k, u_k, t_k)
    for (int i = 0; i < nx_; ++i) {              // −I for x_{k+1}
      jac_rows_.push_back(row + i);
      jac_cols_.push_back(stateIndex(k + 1) + i);
    }
    const int link = linkRows(k);
    if (link) {                                  // t_k − t_{k+1}
      jac_rows_.push_back(row + nx_);
      jac_cols_.push_back(timeIndex(k));
      jac_rows_.push_back(row + nx_);
      jac_cols_.push_back(timeIndex(k + 1));
    }
    const int path = row + nx_ + link;
    const int ne = static_cast<int>(endPath(k).size());
    dense(path, np_, stateIndex(k), nx_ + nu_);
    dense(path + np_, ne, stateIndex(k + 1), nx_);
    dense(path + np_, ne, controlIndex(k), nu_);
    if (k >= 1) dense(path + np_ + ne, ni_, stateIndex(k), nx_ + nu_);
    dense(stageRow(k), innerPoints() * nc_, stateIndex(k), nz_);  // state-only constraints at the inner RK4 stage points
  }
  dense(final_row_, nf_, stateIndex(N_), nx_);  // the final conditions e(x_N)
  if (problem_.integralConstrained())
    for (int k = 0; k < N_; ++k) dense(integralRow(), 1, stateIndex(k), nz_);  // Σ_k q_k(z_k) / Q_max

  // Hessian: lower triangle of the union of the interval blocks {x_k, u_k, t_k} and the end
  // node blocks {x_{k+1}, u_k}; each block gets a local → global position table.
  std::map<std::pair<int, int>, int> position;
  auto indexOf = [&](int a, int b) {
    if (a < b) std::swap(a, b);
    auto it = position.find({a, b});
    if (it != position.end()) return it->second;
    const int index = static_cast<int>(hess_rows_.size());
    position[{a, b}] = index;
    hess_rows_.push_back(a);
    hess_cols_.push_back(b);
    return index;
  };
  interval_hessian_index_.resize(N_);
  end_node_hessian_index_.resize(N_);
  std::vector<int> vars(nz_), end_vars(nx_ + nu_);
  for (int k = 0; k < N_; ++k) {
    for (int i = 0; i < nz_; ++i) vars[i] = stateIndex(k) + i;  // (x_k, u_k, t_k) are contiguous
    interval_hessian_index_[k].assign(nz_ * nz_, -1);
    for (int i = 0; i < nz_; ++i)
      for (int j = 0; j <= i; ++j) interval_hessian_index_[k][i * nz_ + j] = indexOf(vars[i], vars[j]);
    for (int i = 0; i < nx_; ++i) end_vars[i] = stateIndex(k + 1) + i;
    for (int i = 0; i < nu_; ++i) end_vars[nx_ + i] = controlIndex(k) + i;
    const int ne = nx_ + nu_;
    end_node_hessian_index_[k].assign(ne * ne, -1);
    for (int i = 0; i < ne; ++i)
      for (int j = 0; j < ne; ++j)
        if (end_vars[i] >= end_vars[j]) end_node_hessian_index_[k][i * ne + j] = indexOf(end_vars[i], end_vars[j]);
  }
}

Eigen::VectorXd MultipleShooting::pack(const GridTrajectory& t) const { return layout().pack(t); }

void MultipleShooting::setDuration(Eigen::Ref<Eigen::VectorXd> w, double t_final) const { layout().setDuration(w, t_final); }

GridTrajectory MultipleShooting::unpack(const Eigen::Ref<const Eigen::VectorXd>& w) const { return layout().unpack(w); }

void MultipleShooting::bounds(Eigen::Ref<Eigen::VectorXd> wl, Eigen::Ref<Eigen::VectorXd> wu,
                              Eigen::Ref<Eigen::VectorXd> gl, Eigen::Ref<Eigen::VectorXd> gu) const {
  for (int k = 0; k <= N_; ++k) {
    wl.segment(stateIndex(k), nx_) = problem_.x_lower;
    wu.segment(stateIndex(k), nx_) = problem_.x_upper;
    if (k == N_) break;
    wl.segment(controlIndex(k), nu_) = problem_.u_lower;
    wu.segment(controlIndex(k), nu_) = problem_.u_upper;
  }
  for (int i = 0; i < nx_; ++i) {
    if (!std::isnan(problem_.x_initial[i])) wl[stateIndex(0) + i] = wu[stateIndex(0) + i] = problem_.x_initial[i];
    if (!std::isnan(problem_.x_final[i])) wl[stateIndex(N_) + i] = wu[stateIndex(N_) + i] = problem_.x_final[i];
  }
  // Every copy of the duration carries its bounds, so that no interval is ever integrated over
  // a negative time, even where the links are violated (restoration phase). A fixed duration
  // fixes every copy, and then there are no link rows (linkRows()).
  for (int k = 0; k < N_; ++k) {
    wl[timeIndex(k)] = problem_.t_final_lower;
    wu[timeIndex(k)] = problem_.t_final_upper;
  }
  for (int k = 0; k < N_; ++k) {
    const int row = interval_row_[k];
    const int path = pathRow(k);
    gl.segment(row, path - row).setZero();  // continuity and the duration link
    gu.segment(row, path - row).setZero();
    for (int j = 0; j < np_; ++j) {
      gl[path + j] = problem_.path_constraints[j].scale * problem_.path_constraints[j].lower;
      gu[path + j] = problem_.path_constraints[j].scale * problem_.path_constraints[j].upper;
    }
    const std::vector<int>& end = endPath(k);
    const int ne = static_cast<int>(end.size());
    for (int e = 0; e < ne; ++e) {
      gl[path + np_ + e] = problem_.path_constraints[end[e]].scale * problem_.path_constraints[end[e]].lower;
      gu[path + np_ + e] = problem_.path_constraints[end[e]].scale * problem_.path_constraints[end[e]].upper;
    }
    if (k >= 1)
      for (int j = 0; j < ni_; ++j) {
        gl[path + np_ + ne + j] = problem_.interior_node_constraints[j].lower;
        gu[path + np_ + ne + j] = problem_.interior_node_constraints[j].upper;
      }
    for (int q = 0; q < innerPoints(); ++q)
      for (int c = 0; c < nc_; ++c) {
        const OutputBound& b = problem_.path_constraints[stage_path_[c]];
        gl[stageRow(k) + q * nc_ + c] = b.scale * b.lower;
        gu[stageRow(k) + q * nc_ + c] = b.scale * b.upper;
      }
  }
  if (nf_ > 0) {
    gl.segment(final_row_, nf_) = problem_.final_lower;
    gu.segment(final_row_, nf_) = problem_.final_upper;
  }
  if (problem_.integralConstrained()) {
    gl[integralRow()] = -kInfinity;
    gu[integralRow()] = 1.0;
  }
}

void MultipleShooting::variableScale(Eigen::Ref<Eigen::VectorXd> scale) const {
  for (int k = 0; k <= N_; ++k) {
    scale.segment(stateIndex(k), nx_) = problem_.x_scale;
    if (k == N_) break;
    scale.segment(controlIndex(k), nu_) = problem_.u_scale;
    scale[timeIndex(k)] = problem_.t_scale;
  }
}

void MultipleShooting::evaluateAugmented(const Eigen::Ref<const Eigen::VectorXd>& x,
                                         const Eigen::Ref<const Eigen::VectorXd>& u, StageRecord& r) {
  problem_.stage->calcDiff(*stage_data_, x, u);
  const StageData& d = *stage_data_;
  r.h = d.values;
  r.K.head(nx_) = d.values.head(nx_);
  r.J.topRows(nx_) = d.jacobian.topRows(nx_);
  double L = 0.0;
  r.J.row(nx_).setZero();
  for (const SquaredOutput& s : problem_.integrand) {
    const double value = d.values[s.index];
    L += s.weight * value * value;
    r.J.row(nx_) += (2.0 * s.weight * value) * d.jacobian.row(s.index);
  }
  r.K[nx_] = L;
}

void MultipleShooting::sweep(const Eigen::Ref<const Eigen::VectorXd>& w) {
  ATSHIFT_DEBUG_CHECK(w.size() == numVariables(), "w: one entry per NLP variable");
  if (cache_valid_ && cached_w_.size() == w.size() && cached_w_ == w) return;
  const double dhs = 1.0 / (N_ * M_);
  const int t_col = nz_ - 1;
  for (int k = 0; k < N_; ++k) {
    const double hs = w[timeIndex(k)] * dhs;
    const auto u = w.segment(controlIndex(k), nu_);
    Y_.head(nx_) = w.segment(stateIndex(k), nx_);
    Y_[nx_] = 0.0;
    SY_.setZero();
    SY_.topLeftCorner(nx_, nx_).setIdentity();
    for (int s = 0; s < M_; ++s) {
      StageRecord* rec = &stages_[(static_cast<std::size_t>(k) * M_ + s) * 4];
      for (int i = 0; i < 4; ++i) {
        StageRecord& r = rec[i];
        r.X = Y_.head(nx_);
        r.SX = SY_.topRows(nx_);
        if (i > 0) {
          r.X.noalias() += (hs * kA[i]) * rec[i - 1].K.head(nx_);
          r.SX.noalias() += (hs * kA[i]) * rec[i - 1].SK.topRows(nx_);
          r.SX.col(t_col).noalias() += (dhs * kA[i]) * rec[i - 1].K.head(nx_);
        }
        evaluateAugmented(r.X, u, r);
        // The first stage point is the start node (x_k, u_k): its values are r.h, and its whole
        // Jacobian is kept for the node constraints. The inner points (every pointStride()-th
        // stage point after it) are where the state-only constraints are imposed.
        if (s == 0 && i == 0) start_jacobians_[k] = stage_data_->jacobian;
        if (innerPointIndex(s * 4 + i) >= 0)
          for (int c = 0; c < nc_; ++c)
            r.Jc.row(c) = problem_.path_constraints[stage_path_[c]].scale *
                          stage_data_->jacobian.row(problem_.path_constraints[stage_path_[c]].index).head(nx_);
        r.SK.noalias() = r.J.leftCols(nx_).lazyProduct(r.SX);  // tiny: no blocked GEMM
        r.SK.middleCols(nx_, nu_) += r.J.rightCols(nu_);
      }
      for (int i = 0; i < 4; ++i) {
        Y_.noalias() += (hs * kB[i]) * rec[i].K;
        SY_.noalias() += (hs * kB[i]) * rec[i].SK;
        SY_.col(t_col).noalias() += (dhs * kB[i]) * rec[i].K;
      }
    }
    F_.col(k) = Y_.head(nx_);
    q_[k] = Y_[nx_];
    SF_.middleCols(static_cast<Eigen::Index>(k) * nz_, nz_) = SY_;
    problem_.stage->calcDiff(*stage_data_, w.segment(stateIndex(k + 1), nx_), u);
    end_nodes_[k].h = stage_data_->values;
    end_nodes_[k].J = stage_data_->jacobian;
  }
  cached_w_ = w;
  cache_valid_ = true;
}

double MultipleShooting::integralObjective(const Eigen::Ref<const Eigen::VectorXd>& w) {
  sweep(w);
  return q_.sum();
}

double MultipleShooting::objective(const Eigen::Ref<const Eigen::VectorXd>& w) {
  sweep(w);
  return problem_.time_weight * w[timeIndex(0)] + (problem_.integralConstrained() ? 0.0 : q_.sum());
}

void MultipleShooting::objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) {
  ATSHIFT_DEBUG_CHECK(g.size() == numVariables(), "gradient: one entry per NLP variable");
  sweep(w);
  g.setZero();
  for (int k = 0; k < N_ && !problem_.integralConstrained(); ++k) {
    const auto S = SF_.middleCols(static_cast<Eigen::Index>(k) * nz_, nz_);
    g.segment(stateIndex(k), nz_) += S.row(nx_).transpose();
  }
  g[timeIndex(0)] += problem_.time_weight;
}

void MultipleShooting::constraints(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> g) {
  ATSHIFT_DEBUG_CHECK(g.size() == numConstraints(), "g: one entry per constraint");
  sweep(w);
  for (int k = 0; k < N_; ++k) {
    const int row = interval_row_[k];
    g.segment(row, nx_) = F_.col(k) - w.segment(stateIndex(k + 1), nx_);
    if (linkRows(k)) g[row + nx_] = w[timeIndex(k)] - w[timeIndex(k + 1)];
    const int path = pathRow(k);
    for (int j = 0; j < np_; ++j) g[path + j] = problem_.path_constraints[j].scale * startValues(k)[problem_.path_constraints[j].index];
    const std::vector<int>& end = endPath(k);
    const int ne = static_cast<int>(end.size());
    for (int e = 0; e < ne; ++e)
      g[path + np_ + e] = problem_.path_constraints[end[e]].scale * end_nodes_[k].h[problem_.path_constraints[end[e]].index];
    if (k >= 1)
      for (int j = 0; j < ni_; ++j)
        g[path + np_ + ne + j] = startValues(k)[problem_.interior_node_constraints[j].index];
    for (int q = 0; q < innerPoints(); ++q) {
      const StageRecord& r = innerPoint(k, q);
      for (int c = 0; c < nc_; ++c)
        g[stageRow(k) + q * nc_ + c] = problem_.path_constraints[stage_path_[c]].scale * r.h[problem_.path_constraints[stage_path_[c]].index];
    }
  }
  if (nf_ > 0) {
    problem_.final_conditions->calc(*final_data_, w.segment(stateIndex(N_), nx_), no_control_);
    g.segment(final_row_, nf_) = final_data_->values;
  }
  if (problem_.integralConstrained()) g[integralRow()] = q_.sum() / problem_.integral_upper;
}

void MultipleShooting::jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& w, Eigen::Ref<Eigen::VectorXd> v) {
  ATSHIFT_DEBUG_CHECK(v.size() == static_cast<Eigen::Index>(jacobianRows().size()), "Jacobian: one value per pattern entry");
  sweep(w);
  int p = 0;
  for (int k = 0; k < N_; ++k) {
    const auto S = SF_.middleCols(static_cast<Eigen::Index>(k) * nz_, nz_);
    for (int r = 0; r < nx_; ++r)
      for (int c = 0; c < nz_; ++c) v[p++] = S(r, c);
    for (int i = 0; i < nx_; ++i) v[p++] = -1.0;
    if (linkRows(k)) {
      v[p++] = 1.0;
      v[p++] = -1.0;
    }
    for (int j = 0; j < np_; ++j)
      for (int c = 0; c < nx_ + nu_; ++c)
        v[p++] = problem_.path_constraints[j].scale * start_jacobians_[k](problem_.path_constraints[j].index, c);
    for (int j : endPath(k))
      for (int c = 0; c < nx_; ++c) v[p++] = problem_.path_constraints[j].scale * end_nodes_[k].J(problem_.path_constraints[j].index, c);
    for (int j : endPath(k))
      for (int c = 0; c < nu_; ++c)
        v[p++] = problem_.path_constraints[j].scale * end_nodes_[k].J(problem_.path_constraints[j].index, nx_ + c);
    if (k >= 1)
      for (int j = 0; j < ni_; ++j)
        for (int c = 0; c < nx_ + nu_; ++c) v[p++] = start_jacobians_[k](problem_.interior_node_constraints[j].index, c);
    // At an inner stage point X(z_k): dh_c/dz = dh_c/dx · dX/dz (no u columns: state-only).
    for (int q = 0; q < innerPoints(); ++q) {
      const StageRecord& r = innerPoint(k, q);
      for (int c = 0; c < nc_; ++c)
        for (int col = 0; col < nz_; ++col) v[p++] = r.Jc.row(c).dot(r.SX.col(col));
    }
  }
  if (nf_ > 0) {
    problem_.final_conditions->calcDiff(*final_data_, w.segment(stateIndex(N_), nx_), no_control_);
    for (int r = 0; r < nf_; ++r)
      for (int c = 0; c < nx_; ++c) v[p++] = final_data_->jacobian(r, c);
  }
  if (problem_.integralConstrained())
    for (int k = 0; k < N_; ++k)
      for (int c = 0; c < nz_; ++c) v[p++] = SF_(nx_, static_cast<Eigen::Index>(k) * nz_ + c) / problem_.integral_upper;
  ATSHIFT_DEBUG_CHECK(p == v.size(), "Jacobian: every pattern entry written");
}

void MultipleShooting::nodeHessian(const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& u,
                                   const Eigen::Ref<const Eigen::VectorXd>& weights, Eigen::Ref<Eigen::MatrixXd> H) {
  problem_.stage->calcHessian(*stage_data_, x, u, weights);
  H = stage_data_->hessian;
}

void MultipleShooting::intervalHessian(int k, const Eigen::Ref<const Eigen::VectorXd>& w,
                                       const Eigen::Ref<const Eigen::VectorXd>& lambda_x, double sigma,
                                       Eigen::Ref<Eigen::MatrixXd> H) {
  // Forward-over-reverse through the RK4 steps of interval k (see the header). Adjoint values
  // (Ybar, Kbar_i, Xbar_i) and their tangents with respect to z = (x_k, u_k, t_k).
  const double dhs = 1.0 / (N_ * M_), hs = w[timeIndex(k)] * dhs;
  const int t_col = nz_ - 1;
  const auto u = w.segment(controlIndex(k), nu_);
  Eigen::VectorXd& Ybar = Y_;
  Eigen::MatrixXd& dYbar = SY_;
  Ybar.head(nx_) = lambda_x;
  Ybar[nx_] = sigma;
  dYbar.setZero();
  H.setZero();
  auto dubar = H.middleRows(nx_, nu_);
  auto dtbar = H.row(t_col);
  for (int s = M_ - 1; s >= 0; --s) {
    const StageRecord* rec = &stages_[(static_cast<std::size_t>(k) * M_ + s) * 4];
    for (int i = 0; i < 4; ++i) {
      Kbar_[i] = (hs * kB[i]) * Ybar;
      dKbar_[i] = (hs * kB[i]) * dYbar;
      dKbar_[i].col(t_col) += (dhs * kB[i]) * Ybar;
      dtbar.noalias() += (dhs * kB[i]) * Ybar.transpose().lazyProduct(rec[i].SK);
      dtbar.noalias() += (dhs * kB[i]) * rec[i].K.transpose().lazyProduct(dYbar);
    }
    for (int i = 3; i >= 0; --i) {
      const StageRecord& r = rec[i];
      // Hessian of Kbar_i' f_aug at the stage: the stage function's with the dynamics weights
      // and the integrand's chain rule: d²(c·h²) = 2c(∇h∇h' + h∇²h).
      weights_.setZero();
      weights_.head(nx_) = Kbar_[i].head(nx_);
      const double wq = Kbar_[i][nx_];
      for (const SquaredOutput& sq : problem_.integrand) weights_[sq.index] += 2.0 * wq * sq.weight * r.h[sq.index];
      // The first stage point is the start node (x_k, u_k), where dZ = [I 0]: its constraints'
      // Hessian joins this stage's and lands in the (x_k, u_k) block, saving a model Hessian.
      // At an inner point X_i(z) (innerPointIndex) the state-only constraints
      // c(X_i(z)) are imposed: their second derivatives join this stage's Hessian (the term
      // dX_i'·∇²c·dX_i, through dZ below) and their gradient seeds the stage's adjoint Xbar_i
      // (the term Σ ∇c_j·∇²X_i,j, through the reverse sweep over the earlier stages).
      if (s == 0 && i == 0) weights_ += start_weights_;
      const int q = innerPointIndex(s * 4 + i);  // -1: not an inner point (the start node is not one)
      if (q >= 0)
        for (int c = 0; c < nc_; ++c)
          weights_[problem_.path_constraints[stage_path_[c]].index] +=
              problem_.path_constraints[stage_path_[c]].scale * stage_weights_[q * nc_ + c];
      // calcDiff first: the integrand's outer products need the Jacobian at this stage point.
      if (wq != 0.0) problem_.stage->calcDiff(*stage_data_, r.X, u);
      problem_.stage->calcHessian(*stage_data_, r.X, u, weights_);
      H_stage_ = stage_data_->hessian;
      if (wq != 0.0)
        for (const SquaredOutput& sq : problem_.integrand)
          H_stage_.noalias() += (2.0 * wq * sq.weight) * (stage_data_->jacobian.row(sq.index).transpose() *
                                                           stage_data_->jacobian.row(sq.index));
      dZ_.topRows(nx_) = r.SX;
      dZ_.bottomRows(nu_).setZero();
      dZ_.bottomRightCorner(nu_, nu_ + 1).leftCols(nu_).setIdentity();
      Xbar_[i].noalias() = r.J.transpose().lazyProduct(Kbar_[i]);
      if (q >= 0) Xbar_[i].head(nx_).noalias() += r.Jc.transpose() * stage_weights_.segment(q * nc_, nc_);
      dXbar_[i].noalias() = H_stage_.lazyProduct(dZ_);
      dXbar_[i].noalias() += r.J.transpose().lazyProduct(dKbar_[i]);
      dubar += dXbar_[i].bottomRows(nu_);
      Ybar.head(nx_) += Xbar_[i].head(nx_);
      dYbar.topRows(nx_) += dXbar_[i].topRows(nx_);
      if (i > 0) {
        const StageRecord& prev = rec[i - 1];
        Kbar_[i - 1].head(nx_) += (hs * kA[i]) * Xbar_[i].head(nx_);
        dKbar_[i - 1].topRows(nx_) += (hs * kA[i]) * dXbar_[i].topRows(nx_);
        dKbar_[i - 1].col(t_col).head(nx_) += (dhs * kA[i]) * Xbar_[i].head(nx_);
        dtbar.noalias() += (dhs * kA[i]) * Xbar_[i].head(nx_).transpose().lazyProduct(prev.SK.topRows(nx_));
        dtbar.noalias() += (dhs * kA[i]) * prev.K.head(nx_).transpose().lazyProduct(dXbar_[i].topRows(nx_));
      }
    }
  }
  H.topRows(nx_) = dYbar.topRows(nx_);
}

void MultipleShooting::hessianValues(const Eigen::Ref<const Eigen::VectorXd>& w, double sigma,
                                     const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> v) {
  ATSHIFT_DEBUG_CHECK(lambda.size() == numConstraints(), "lambda: one multiplier per constraint");
  ATSHIFT_DEBUG_CHECK(v.size() == static_cast<Eigen::Index>(hessianRows().size()), "Hessian: one value per pattern entry");
  sweep(w);
  v.setZero();
  const int ne = nx_ + nu_;
  // The adjoint seed of the quadrature state q: the objective's factor, or the bounded row's
  // multiplier over its normalisation.
  const double quadrature_weight =
      problem_.integralConstrained() ? lambda[integralRow()] / problem_.integral_upper : sigma;
  for (int k = 0; k < N_; ++k) {
    const int row = interval_row_[k];
    // Start node (x_k, u_k): path constraints, interior constraints, initial stationarity; their
    // Hessian is taken with the interval's first RK4 stage, at the same point.
    start_weights_.setZero();
    const int path = pathRow(k);
    for (int j = 0; j < np_; ++j) start_weights_[problem_.path_constraints[j].index] += problem_.path_constraints[j].scale * lambda[path + j];
    if (k >= 1)
      for (int j = 0; j < ni_; ++j)
        start_weights_[problem_.interior_node_constraints[j].index] += lambda[path + np_ + endPath(k).size() + j];
    stage_weights_ = lambda.segment(stageRow(k), innerPoints() * nc_);
    intervalHessian(k, w, lambda.segment(row, nx_), quadrature_weight, H_local_);
    const std::vector<int>& index = interval_hessian_index_[k];
    for (int i = 0; i < nz_; ++i)
      for (int j = 0; j <= i; ++j) v[index[i * nz_ + j]] += 0.5 * (H_local_(i, j) + H_local_(j, i));
    // End node (x_{k+1}, u_k): path constraints.
    weights_.setZero();
    const std::vector<int>& end = endPath(k);
    for (std::size_t e = 0; e < end.size(); ++e)
      weights_[problem_.path_constraints[end[e]].index] += problem_.path_constraints[end[e]].scale * lambda[path + np_ + e];
    if (weights_.cwiseAbs().maxCoeff() > 0.0) {
      nodeHessian(w.segment(stateIndex(k + 1), nx_), w.segment(controlIndex(k), nu_), weights_, H_node_);
      const std::vector<int>& end_index = end_node_hessian_index_[k];
      for (int i = 0; i < ne; ++i)
        for (int j = 0; j < ne; ++j)
          if (end_index[i * ne + j] >= 0) v[end_index[i * ne + j]] += H_node_(i, j);
    }
  }
  // The final conditions' Hessian is in x_N alone: the states' part of the last end node's block.
  if (nf_ > 0) {
    problem_.final_conditions->calcHessian(*final_data_, w.segment(stateIndex(N_), nx_), no_control_,
                                           lambda.segment(final_row_, nf_));
    const std::vector<int>& end_index = end_node_hessian_index_[N_ - 1];
    for (int i = 0; i < nx_; ++i)
      for (int j = 0; j <= i; ++j) v[end_index[i * ne + j]] += 0.5 * (final_data_->hessian(i, j) + final_data_->hessian(j, i));
  }
}

MultipleShooting::Meaning MultipleShooting::constraintMeaning(int row) const {
  if (row < 0 || row >= m_) throw std::out_of_range("MultipleShooting: no constraint row " + std::to_string(row));
  Meaning m;
  if (row >= final_row_) {
    if (row == integralRow()) m.kind = Meaning::Integral;
    else m.kind = Meaning::Final, m.entry = row - final_row_;
    m.interval = N_ - 1;
    m.time_fraction = 1.0;
    return m;
  }
  const int k = static_cast<int>(std::upper_bound(interval_row_.begin(), interval_row_.end(), row) - interval_row_.begin()) - 1;
  m.interval = k;
  const int local = row - interval_row_[k];
  const double start = static_cast<double>(k) / N_, end = static_cast<double>(k + 1) / N_;
  if (local < nx_) return {Meaning::Continuity, k, local, end};
  if (local < nx_ + linkRows(k)) return {Meaning::DurationLink, k, 0, end};
  int path = row - pathRow(k);
  if (path < np_) return {Meaning::Path, k, problem_.path_constraints[path].index, start};
  path -= np_;
  const std::vector<int>& at_end = endPath(k);
  if (path < static_cast<int>(at_end.size()))
    return {Meaning::Path, k, problem_.path_constraints[at_end[path]].index, end};
  path -= static_cast<int>(at_end.size());
  if (k >= 1) {
    if (path < ni_) return {Meaning::InteriorNode, k, problem_.interior_node_constraints[path].index, start};
    path -= ni_;
  }
  // An inner point q of the interval: RK4 stage j = (q + 1)·stride, step j/4, stage j mod 4.
  const int q = path / nc_, c = path % nc_;
  const int stage = (q + 1) * pointStride();
  static constexpr double kStageTime[4] = {0.0, 0.5, 0.5, 1.0};
  const double within = (stage / 4 + kStageTime[stage % 4]) / M_;
  return {Meaning::Path, k, problem_.path_constraints[stage_path_[c]].index, start + within / N_};
}

MultipleShooting::Meaning MultipleShooting::variableMeaning(int index) const {
  if (index < 0 || index >= n_) throw std::out_of_range("MultipleShooting: no variable " + std::to_string(index));
  const int k = index / nz_, local = index % nz_;
  if (k == N_ || local < nx_) return {Meaning::State, k, local, static_cast<double>(k) / N_};
  if (local < nx_ + nu_) return {Meaning::Control, k, local - nx_, (k + 0.5) / N_};
  return {Meaning::Duration, k, 0, 1.0};
}

bool MultipleShooting::relaxableConstraint(int row) const {
  const Meaning::Kind kind = constraintMeaning(row).kind;
  return kind != Meaning::Continuity && kind != Meaning::DurationLink;
}

bool MultipleShooting::relaxableBound(int index) const {
  const Meaning m = variableMeaning(index);
  return m.kind == Meaning::Control || (m.kind == Meaning::State && m.interval > 0);
}

}  // namespace atshift::ocp
