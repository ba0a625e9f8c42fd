#include "atshift/ocp/elastic_nlp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace atshift::ocp {
namespace {
double distance(double value, double lower, double upper) {
  return value < lower ? lower - value : value > upper ? value - upper : 0.0;
}
}  // namespace

ElasticNlp::ElasticNlp(Nlp& nlp, const Eigen::Ref<const Eigen::VectorXd>& w0)
    : nlp_(nlp), n_(nlp.numVariables()), m_(nlp.numConstraints()) {
  if (w0.size() != n_) throw std::invalid_argument("ElasticNlp: the start has the wrong size");
  w_lo_.resize(n_);
  w_hi_.resize(n_);
  g_lo_.resize(m_);
  g_hi_.resize(m_);
  w_scale_.resize(n_);
  g_.resize(m_);
  nlp_.bounds(w_lo_, w_hi_, g_lo_, g_hi_);
  nlp_.variableScale(w_scale_);
  // Relaxed: the rows with a finite side, the bounds with a finite side, where the Nlp allows it.
  for (int i = 0; i < m_; ++i)
    if (nlp_.relaxableConstraint(i) && (std::isfinite(g_lo_[i]) || std::isfinite(g_hi_[i]))) row_of_.push_back(i);
  for (int j = 0; j < n_; ++j)
    if (nlp_.relaxableBound(j) && (std::isfinite(w_lo_[j]) || std::isfinite(w_hi_[j]))) bound_of_.push_back(j);
  rows_ = static_cast<int>(row_of_.size());
  bounds_ = static_cast<int>(bound_of_.size());

  // Scales: a row's sensitivity to typical moves of the variables at w0, a bound's variable scale.
  const std::vector<int>& jr = nlp_.jacobianRows();
  const std::vector<int>& jc = nlp_.jacobianCols();
  Eigen::VectorXd jacobian(static_cast<Eigen::Index>(jr.size()));
  nlp_.jacobianValues(w0, jacobian);
  Eigen::VectorXd sensitivity = Eigen::VectorXd::Zero(m_);
  for (std::size_t k = 0; k < jr.size(); ++k)
    sensitivity[jr[k]] += std::abs(jacobian[static_cast<Eigen::Index>(k)]) * w_scale_[jc[k]];
  const double floor = 1e-8 * std::max(sensitivity.size() > 0 ? sensitivity.maxCoeff() : 1.0, 1e-300);
  weight_.resize(rows_ + bounds_);
  for (int r = 0; r < rows_; ++r) weight_[r] = 1.0 / std::max(sensitivity[row_of_[static_cast<std::size_t>(r)]], floor);
  for (int b = 0; b < bounds_; ++b) weight_[rows_ + b] = 1.0 / w_scale_[bound_of_[static_cast<std::size_t>(b)]];

  // Jacobian: the Nlp's pattern, then −1 and +1 for each relaxed row's slacks, then the bound rows.
  jac_rows_ = jr;
  jac_cols_ = jc;
  for (int r = 0; r < rows_; ++r) {
    const int row = row_of_[static_cast<std::size_t>(r)];
    jac_rows_.insert(jac_rows_.end(), {row, row});
    jac_cols_.insert(jac_cols_.end(), {n_ + 2 * r, n_ + 2 * r + 1});
  }
  for (int b = 0; b < bounds_; ++b) {
    const int row = m_ + b, slack = n_ + 2 * (rows_ + b);
    jac_rows_.insert(jac_rows_.end(), {row, row, row});
    jac_cols_.insert(jac_cols_.end(), {bound_of_[static_cast<std::size_t>(b)], slack, slack + 1});
  }
}

void ElasticNlp::bounds(Eigen::Ref<Eigen::VectorXd> w_lower, Eigen::Ref<Eigen::VectorXd> w_upper,
                        Eigen::Ref<Eigen::VectorXd> g_lower, Eigen::Ref<Eigen::VectorXd> g_upper) const {
  w_lower.head(n_) = w_lo_;
  w_upper.head(n_) = w_hi_;
  // The bound is a row now. A range's variable may pass it by kBoundReach of its scale at most
  // (a relaxed engine speed must not reach standstill, where the model leaves its domain); a
  // fixed value (an end state) is free, so that the hard part stays feasible. A feasible point
  // lies inside, so a positive least violation in the wider box is still evidence.
  constexpr double kFree = std::numeric_limits<double>::infinity();
  for (int j : bound_of_) {
    const bool fixed = w_lo_[j] == w_hi_[j];
    w_lower[j] = fixed ? -kFree : w_lo_[j] - kBoundReach * w_scale_[j];
    w_upper[j] = fixed ? kFree : w_hi_[j] + kBoundReach * w_scale_[j];
  }
  w_lower.tail(2 * (rows_ + bounds_)).setZero();
  w_upper.tail(2 * (rows_ + bounds_)).setConstant(std::numeric_limits<double>::infinity());
  g_lower.head(m_) = g_lo_;
  g_upper.head(m_) = g_hi_;
  for (int b = 0; b < bounds_; ++b) {
    g_lower[m_ + b] = w_lo_[bound_of_[static_cast<std::size_t>(b)]];
    g_upper[m_ + b] = w_hi_[bound_of_[static_cast<std::size_t>(b)]];
  }
}

void ElasticNlp::variableScale(Eigen::Ref<Eigen::VectorXd> scale) const {
  scale.head(n_) = w_scale_;
  for (int k = 0; k < rows_ + bounds_; ++k) scale.segment(n_ + 2 * k, 2).setConstant(1.0 / weight_[k]);
}

double ElasticNlp::objective(const Eigen::Ref<const Eigen::VectorXd>& z) {
  double sum = 0.0;
  for (int k = 0; k < rows_ + bounds_; ++k) sum += weight_[k] * (z[n_ + 2 * k] + z[n_ + 2 * k + 1]);
  return sum;
}

void ElasticNlp::objectiveGradient(const Eigen::Ref<const Eigen::VectorXd>& /*z*/, Eigen::Ref<Eigen::VectorXd> gradient) {
  gradient.head(n_).setZero();
  for (int k = 0; k < rows_ + bounds_; ++k) gradient.segment(n_ + 2 * k, 2).setConstant(weight_[k]);
}

void ElasticNlp::constraints(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> g) {
  nlp_.constraints(z.head(n_), g.head(m_));
  for (int r = 0; r < rows_; ++r) g[row_of_[static_cast<std::size_t>(r)]] += z[n_ + 2 * r + 1] - z[n_ + 2 * r];
  for (int b = 0; b < bounds_; ++b) {
    const int slack = n_ + 2 * (rows_ + b);
    g[m_ + b] = z[bound_of_[static_cast<std::size_t>(b)]] - z[slack] + z[slack + 1];
  }
}

void ElasticNlp::jacobianValues(const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Ref<Eigen::VectorXd> values) {
  const Eigen::Index inner = static_cast<Eigen::Index>(nlp_.jacobianRows().size());
  nlp_.jacobianValues(z.head(n_), values.head(inner));
  Eigen::Index k = inner;
  for (int r = 0; r < rows_; ++r) {
    values[k++] = -1.0;
    values[k++] = 1.0;
  }
  for (int b = 0; b < bounds_; ++b) {
    values[k++] = 1.0;
    values[k++] = -1.0;
    values[k++] = 1.0;
  }
}

void ElasticNlp::hessianValues(const Eigen::Ref<const Eigen::VectorXd>& z, double /*sigma*/,
                               const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> values) {
  // The objective and the slacks are linear: only the Nlp's rows curve, weighted by their
  // multipliers; the Nlp's own objective is not in this problem (σ = 0).
  nlp_.hessianValues(z.head(n_), 0.0, lambda.head(m_), values);
}

Eigen::VectorXd ElasticNlp::start(const Eigen::Ref<const Eigen::VectorXd>& w0) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(numVariables());
  z.head(n_) = w0;
  nlp_.constraints(w0, g_);
  // Each slack at the violation the start has, so that the start satisfies every relaxed row.
  for (int r = 0; r < rows_; ++r) {
    const int i = row_of_[static_cast<std::size_t>(r)];
    z[n_ + 2 * r] = std::max(0.0, g_[i] - g_hi_[i]);
    z[n_ + 2 * r + 1] = std::max(0.0, g_lo_[i] - g_[i]);
  }
  for (int b = 0; b < bounds_; ++b) {
    const int j = bound_of_[static_cast<std::size_t>(b)], slack = n_ + 2 * (rows_ + b);
    z[slack] = std::max(0.0, w0[j] - w_hi_[j]);
    z[slack + 1] = std::max(0.0, w_lo_[j] - w0[j]);
  }
  return z;
}

std::vector<ElasticItem> ElasticNlp::items(const Eigen::Ref<const Eigen::VectorXd>& z) {
  nlp_.constraints(z.head(n_), g_);
  std::vector<ElasticItem> out;
  out.reserve(static_cast<std::size_t>(rows_ + bounds_));
  for (int r = 0; r < rows_; ++r) {
    const int i = row_of_[static_cast<std::size_t>(r)];
    out.push_back({false, i, g_[i], g_lo_[i], g_hi_[i], distance(g_[i], g_lo_[i], g_hi_[i]), 1.0 / weight_[r]});
  }
  for (int b = 0; b < bounds_; ++b) {
    const int j = bound_of_[static_cast<std::size_t>(b)];
    out.push_back({true, j, z[j], w_lo_[j], w_hi_[j], distance(z[j], w_lo_[j], w_hi_[j]), 1.0 / weight_[rows_ + b]});
  }
  return out;
}

MinimumViolation solveMinimumViolation(Nlp& nlp, const Eigen::VectorXd& w0, const IpoptOptions& options, double tolerance) {
  ElasticNlp elastic(nlp, w0);
  MinimumViolation result;
  // The slacks' bounds at zero are where the optimum of a feasible problem lies: the default
  // barrier start would push them off it first. A warm start of the primal alone is enough.
  IpoptOptions o = options;
  o.warm_start = false;
  result.solver = solveWithIpopt(elastic, elastic.start(w0), o);
  result.w = result.solver.primal.head(nlp.numVariables());
  for (const ElasticItem& item : elastic.items(result.solver.primal)) {
    result.total += item.scaledViolation();
    if (item.scaledViolation() > tolerance) result.violated.push_back(item);
  }
  std::sort(result.violated.begin(), result.violated.end(),
            [](const ElasticItem& a, const ElasticItem& b) { return a.scaledViolation() > b.scaledViolation(); });
  return result;
}

}  // namespace atshift::ocp
