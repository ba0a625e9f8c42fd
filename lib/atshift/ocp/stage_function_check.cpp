#include "atshift/ocp/stage_function_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

namespace atshift::ocp {

namespace {

std::string outputName(int i, int nx) { return i < nx ? "f[" + std::to_string(i) + "]" : "y[" + std::to_string(i - nx) + "]"; }
std::string variableName(int j, int nx) { return j < nx ? "x[" + std::to_string(j) + "]" : "u[" + std::to_string(j - nx) + "]"; }

// How far outside its bound an entry fell (infinite for NaN or a zero bound).
double excess(const StageFunctionEntry& entry) {
  const double difference = std::abs(entry.analytic - entry.finite_difference);
  if (!std::isfinite(difference) || entry.bound <= 0.0) return std::numeric_limits<double>::infinity();
  return difference / entry.bound;
}

// Counts one judged entry the way the test suite's checker does, keeping the entries to report.
class Tally {
 public:
  Tally(StageFunctionCheck& result, const StageFunctionCheckOptions& options) : result_(result), options_(options) {}

  void add(const EntryJudgement& judgement, StageFunctionEntry entry) {
    ++result_.compared;
    entry.bound = judgement.bound;
    if (judgement.resolution == EntryResolution::Negligible) {
      ++result_.negligible;
    } else if (judgement.resolution != EntryResolution::Zero) {
      ++result_.nonzero;
      if (judgement.resolution == EntryResolution::Checked)
        ++result_.checked;
      else if (static_cast<int>(result_.unresolved.size()) < options_.reported_entries)
        result_.unresolved.push_back(entry);
    }
    if (!judgement.passed) {
      ++result_.failed;
      failures_.push_back(entry);
    }
  }

  void finish() {
    std::stable_sort(failures_.begin(), failures_.end(),
                     [](const StageFunctionEntry& a, const StageFunctionEntry& b) { return excess(a) > excess(b); });
    if (static_cast<int>(failures_.size()) > options_.reported_entries) failures_.resize(std::max(0, options_.reported_entries));
    result_.worst = std::move(failures_);
  }

 private:
  StageFunctionCheck& result_;
  const StageFunctionCheckOptions& options_;
  std::vector<StageFunctionEntry> failures_;
};

Eigen::VectorXd scalesAt(const Eigen::VectorXd& given, const Eigen::VectorXd& point, const char* what) {
  if (given.size() == 0) {
    Eigen::VectorXd scales = point.cwiseAbs();
    for (Eigen::Index j = 0; j < scales.size(); ++j)
      if (!(scales[j] > 0.0)) scales[j] = 1.0;
    return scales;
  }
  if (given.size() != point.size())
    throw std::invalid_argument(std::string("checkStageFunction: ") + what + " has " + std::to_string(given.size()) +
                                " entries, expected " + std::to_string(point.size()));
  for (Eigen::Index j = 0; j < given.size(); ++j)
    if (!(given[j] > 0.0) || !std::isfinite(given[j]))
      throw std::invalid_argument(std::string("checkStageFunction: ") + what + "[" + std::to_string(j) +
                                  "] is not a positive number");
  return given;
}

}  // namespace

std::string StageFunctionEntry::name(int nx) const {
  switch (kind) {
    case Kind::Value: return outputName(output, nx) + " of calcDiff";
    case Kind::Jacobian: return "d" + outputName(output, nx) + "/d" + variableName(variable, nx);
    case Kind::Hessian:
      return "d2" + outputName(output, nx) + "/d" + variableName(variable, nx) + "d" + variableName(second, nx);
  }
  return "";
}

bool StageFunctionCheck::passed() const {
  return failed == 0 && checked > 0 && uncheckedFraction() <= max_unchecked_fraction;
}

std::string StageFunctionCheck::report() const {
  std::ostringstream out;
  const double fraction = uncheckedFraction();
  out << (passed() ? "passed: " : "FAILED: ") << compared << " entries compared, " << nonzero << " nonzero (and "
      << negligible << " at rounding level), " << checked << " checked, " << unchecked() << " unchecked ("
      << 100.0 * fraction << " %), " << failed << " failed";
  if (checked == 0) out << "; nothing checked";
  else if (fraction > max_unchecked_fraction) out << "; too many unchecked entries";
  for (const StageFunctionEntry& entry : worst)
    out << "\n  " << entry.name(nx) << ": analytic " << entry.analytic << ", "
        << (entry.kind == StageFunctionEntry::Kind::Value ? "calc " : "finite difference ") << entry.finite_difference
        << ", |difference| " << std::abs(entry.analytic - entry.finite_difference) << " > bound " << entry.bound;
  for (const StageFunctionEntry& entry : unresolved)
    out << "\n  unchecked " << entry.name(nx) << ": analytic " << entry.analytic << ", finite difference "
        << entry.finite_difference << ", bound " << entry.bound;
  return out.str();
}

StageFunctionCheck checkStageFunction(const StageFunction& function, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                      const StageFunctionCheckOptions& options) {
  const int nx = function.nx(), nu = function.nu(), nh = function.nh(), nz = nx + nu;
  if (x.size() != nx || u.size() != nu)
    throw std::invalid_argument("checkStageFunction: x and u have " + std::to_string(x.size()) + " and " +
                                std::to_string(u.size()) + " entries, the function takes " + std::to_string(nx) +
                                " and " + std::to_string(nu));
  Eigen::VectorXd z(nz), scales(nz);
  z << x, u;
  scales << scalesAt(options.x_scales, x, "x_scales"), scalesAt(options.u_scales, u, "u_scales");

  std::unique_ptr<StageData> data = function.createData();
  const auto values = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {
    function.calc(*data, v.head(nx), v.tail(nu));
    return data->values;
  };
  const auto jacobian = [&](const Eigen::VectorXd& v) -> Eigen::VectorXd {  // column-major: (i, j) at i + j·nh
    function.calcDiff(*data, v.head(nx), v.tail(nu));
    return Eigen::Map<const Eigen::VectorXd>(data->jacobian.data(), data->jacobian.size());
  };

  StageFunctionCheck result;
  result.nx = nx;
  result.max_unchecked_fraction = options.differences.max_unchecked_fraction;
  Tally tally(result, options);

  // The analytic values and Jacobian in data of their own, so that values calcDiff does not set
  // cannot pass for calc's.
  const Eigen::VectorXd h = values(z);
  const std::unique_ptr<StageData> analytic = function.createData();
  function.calcDiff(*analytic, x, u);
  const Eigen::VectorXd& h_of_calc_diff = analytic->values;
  const Eigen::MatrixXd& J = analytic->jacobian;
  const DifferenceTable of_values = centralDifferences(values, z, scales, options.differences);

  // The values of calcDiff are calc's: the same up to round-off of the row's terms.
  const double eps = std::numeric_limits<double>::epsilon();
  for (int i = 0; i < nh; ++i) {
    EntryJudgement same;
    same.bound = options.differences.roundoff_factor * eps * of_values.magnitude[i];
    same.passed = std::abs(h_of_calc_diff[i] - h[i]) <= same.bound;
    same.resolution = EntryResolution::Zero;  // counted as compared, not as a derivative entry
    tally.add(same, {StageFunctionEntry::Kind::Value, i, 0, 0, h_of_calc_diff[i], h[i], 0.0});
  }
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nh; ++i)
      tally.add(judgeEntry(of_values, i, j, J(i, j), scales[j], options.differences),
                {StageFunctionEntry::Kind::Jacobian, i, j, 0, J(i, j), of_values.fine(i, j), 0.0});

  if (options.hessians) {
    const DifferenceTable of_jacobian = centralDifferences(jacobian, z, scales, options.differences);
    for (int i = 0; i < nh; ++i) {
      function.calcHessian(*data, x, u, Eigen::VectorXd::Unit(nh, i));
      const Eigen::MatrixXd H = data->hessian;
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < nz; ++j) {
          const Eigen::Index row = i + static_cast<Eigen::Index>(j) * nh;  // ∂J_ij/∂z_k
          tally.add(judgeEntry(of_jacobian, row, k, H(j, k), scales[k], options.differences),
                    {StageFunctionEntry::Kind::Hessian, i, j, k, H(j, k), of_jacobian.fine(row, k), 0.0});
        }
    }
  }
  tally.finish();
  return result;
}

}  // namespace atshift::ocp
