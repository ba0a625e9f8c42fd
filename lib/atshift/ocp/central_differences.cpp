#include "atshift/ocp/central_differences.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace atshift::ocp {

DifferenceTable centralDifferences(const VectorFunction& f, const Eigen::VectorXd& x, const Eigen::VectorXd& scales,
                                   const DifferenceCheckOptions& options, const Eigen::VectorXd& term_magnitudes) {
  const Eigen::Index n = x.size();
  if (n == 0) throw std::invalid_argument("centralDifferences: no variables");
  if (scales.size() != n || !(scales.minCoeff() > 0.0))
    throw std::invalid_argument("centralDifferences: one positive scale per variable expected");
  DifferenceTable t;
  std::vector<double> steps(static_cast<std::size_t>(n));
  for (Eigen::Index j = 0; j < n; ++j) {
    steps[static_cast<std::size_t>(j)] = options.relative_step * scales[j];
    for (int level = 0; level < 2; ++level) {
      const double h = steps[static_cast<std::size_t>(j)] / (level == 0 ? 1.0 : 2.0);
      Eigen::VectorXd xp = x, xm = x;
      xp[j] = x[j] + h;
      xm[j] = x[j] - h;
      const Eigen::VectorXd fp = f(xp), fm = f(xm);
      if (j == 0 && level == 0) {
        t.fine.resize(fp.size(), n);
        t.coarse.resize(fp.size(), n);
        t.magnitude = Eigen::VectorXd::Zero(fp.size());
      }
      if (fp.size() != t.fine.rows() || fm.size() != t.fine.rows())
        throw std::invalid_argument("centralDifferences: f changed its size");
      (level == 0 ? t.coarse : t.fine).col(j) = (fp - fm) / (xp[j] - xm[j]);  // the steps as represented
      t.magnitude = t.magnitude.cwiseMax(fp.cwiseAbs()).cwiseMax(fm.cwiseAbs());
    }
  }
  const Eigen::Index m = t.fine.rows();
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < n; ++j) t.magnitude[i] += std::abs(t.coarse(i, j)) * scales[j];
  if (term_magnitudes.size() > 0) {
    if (term_magnitudes.size() != m) throw std::invalid_argument("centralDifferences: one term magnitude per output");
    t.magnitude += term_magnitudes.cwiseAbs();
  }
  const double eps = std::numeric_limits<double>::epsilon();
  t.estimate.resize(m, n);
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i < m; ++i)
      t.estimate(i, j) = std::abs(t.coarse(i, j) - t.fine(i, j)) +
                         options.roundoff_factor * eps * t.magnitude[i] / steps[static_cast<std::size_t>(j)];
  return t;
}

EntryJudgement judgeEntry(const DifferenceTable& table, Eigen::Index i, Eigen::Index j, double analytic, double scale,
                          const DifferenceCheckOptions& options) {
  const double eps = std::numeric_limits<double>::epsilon();
  const double estimate = table.estimate(i, j);
  EntryJudgement judgement;
  judgement.bound = options.estimate_factor * estimate + options.relative_tolerance * std::abs(analytic);
  judgement.passed = std::abs(analytic - table.fine(i, j)) <= judgement.bound;  // false on NaN
  if (analytic == 0.0)
    judgement.resolution = EntryResolution::Zero;
  else if (std::abs(analytic) * scale <= options.negligible_factor * eps * table.magnitude[i])
    judgement.resolution = EntryResolution::Negligible;  // rounding noise of an exact zero
  else if (options.estimate_factor * estimate <= options.resolution * std::abs(analytic))
    judgement.resolution = EntryResolution::Checked;
  else
    judgement.resolution = EntryResolution::Unchecked;
  return judgement;
}

}  // namespace atshift::ocp
