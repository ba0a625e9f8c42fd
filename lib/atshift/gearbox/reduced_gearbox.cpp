#include "atshift/gearbox/reduced_gearbox.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace atshift {

const char* toString(KktSolveMethod method) {
  switch (method) {
    case KktSolveMethod::Automatic: return "automatic";
    case KktSolveMethod::SparseLdl: return "sparse-ldl";
    case KktSolveMethod::DenseMap: return "dense-map";
  }
  return "?";
}

namespace {

// Debug checks of the constructor's contract, before the reduction reads the set: the
// assembly is the gearbox's, and the locked set names distinct elements of it.
std::vector<int> checkedLockedSet(const Gearbox& gearbox, const GearboxAssembly& assembly, std::vector<int> locked) {
  ATSHIFT_DEBUG_CHECK(assembly.numBodies() == gearbox.numBodies() && assembly.numGearsets() == gearbox.numGearsets() &&
                          assembly.numElements() == gearbox.numElements(),
                      "ReducedGearbox: the assembly is not this gearbox's");
  for (std::size_t k = 0; k < locked.size(); ++k) {
    ATSHIFT_DEBUG_CHECK(locked[k] >= 0 && locked[k] < gearbox.numElements(), "ReducedGearbox: a locked element out of range");
    for (std::size_t j = 0; j < k; ++j)
      ATSHIFT_DEBUG_CHECK(locked[j] != locked[k], "ReducedGearbox: an element locked twice");
  }
  static_cast<void>(gearbox);  // used by the checks only
  static_cast<void>(assembly);
  return locked;
}

}  // namespace

ReducedGearbox::ReducedGearbox(const Gearbox& gearbox, const GearboxAssembly& assembly, std::vector<int> locked,
                               KktSolveMethod method)
    : locked_(checkedLockedSet(gearbox, assembly, std::move(locked))),
      reduction_(reduceLockedBodies(gearbox, locked_)),
      inertia_(assembly.inertia),
      K_(assembly.K),
      kappa_(assembly.kappa) {
  const int n = numBodies();
  const int m = static_cast<int>(K_.cols());
  const int r = reduction_.numReduced();
  const int nT = static_cast<int>(kappa_.cols());

  is_locked_torque_.assign(nT, 0);
  for (int e : locked_) is_locked_torque_[GearboxAssembly::elementTorqueIndex(e)] = 1;

  inertia_reduced_ = Eigen::VectorXd::Zero(r);
  for (int i = 0; i < n; ++i)
    if (reduction_.reduced_index[i] != kHousing) inertia_reduced_[reduction_.reduced_index[i]] += inertia_[i];

  // K_r = P'·K and kappa_r = P'·kappa_free, summing the rows of each group.
  std::vector<Eigen::Triplet<double>> kkt_entries, kappa_entries;
  for (int j = 0; j < m; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K_, j); it; ++it) {
      const int c = reduction_.reduced_index[it.row()];
      if (c == kHousing) continue;
      kkt_entries.emplace_back(c, r + j, it.value());
      kkt_entries.emplace_back(r + j, c, it.value());
    }
  for (int c = 0; c < r; ++c) kkt_entries.emplace_back(c, c, inertia_reduced_[c]);
  for (int t = 0; t < nT; ++t) {
    if (is_locked_torque_[t]) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(kappa_, t); it; ++it) {
      const int c = reduction_.reduced_index[it.row()];
      if (c != kHousing) kappa_entries.emplace_back(c, t, it.value());
    }
  }
  kkt_.resize(r + m, r + m);
  kkt_.setFromTriplets(kkt_entries.begin(), kkt_entries.end());
  // Sums of lever arms of one set within a group cancel when the group holds all the set's
  // members (the set turns as a block): exactly, or to rounding (-S - R + (S + R) is -2.8e-17
  // for S = 0.072, R = 0.16). Either is a zero: a kept 1e-17 would be the only entry of the
  // set's row, and the factorisation's pivot test, relative to that row, would pass a locked set
  // whose redundant locks make it singular. Sums that do not cancel are at least the smallest
  // lever arm of the set.
  std::vector<double> arm_scale(m, 0.0);
  for (int j = 0; j < m; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K_, j); it; ++it)
      arm_scale[j] = std::max(arm_scale[j], std::abs(it.value()));
  kkt_.prune([&](const Eigen::Index& row, const Eigen::Index& col, const double& value) {
    const Eigen::Index set = std::max(row, col) - r;
    return set < 0 ? value != 0.0 : std::abs(value) > 1e-12 * arm_scale[set];
  });
  kkt_.makeCompressed();
  kappa_reduced_.resize(r, nT);
  kappa_reduced_.setFromTriplets(kappa_entries.begin(), kappa_entries.end());
  kappa_reduced_.prune(0.0);
  kappa_reduced_.makeCompressed();

  std::vector<int> group(r + m, 1);
  std::fill(group.begin(), group.begin() + r, 0);
  ldl_.analyze(kkt_, group);
  try {
    ldl_.factorize(kkt_);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(
        "the KKT matrix of the locked set is singular (the locked elements leave the gearsets' constraints "
        "dependent): " + std::string(e.what()));
  }

  for (int t = 0; t < nT; ++t)
    if (kappa_reduced_.col(t).nonZeros() > 0) free_torques_.push_back(t);
  method_ = method == KktSolveMethod::Automatic
                ? automaticSolveMethod(r + m, static_cast<int>(free_torques_.size()), ldl_.factorNonzeros())
                : method;
  if (method_ == KktSolveMethod::DenseMap) {
    dense_map_.resize(r + m, static_cast<Eigen::Index>(free_torques_.size()));
    map_scratch_.resize(r + m);
    computeDenseMap();
  }

  // Reaction trees: nodes are bodies and the housing (index n); edges the locked elements.
  const int ground = n;
  std::vector<std::vector<std::pair<int, int>>> adjacent(n + 1);  // (neighbour, slot)
  for (int slot = 0; slot < static_cast<int>(locked_.size()); ++slot) {
    const ShiftElement& element = gearbox.elements[locked_[slot]];
    const int a = element.first;
    const int b = element.second == kHousing ? ground : element.second;
    adjacent[a].emplace_back(b, slot);
    adjacent[b].emplace_back(a, slot);
  }
  std::vector<char> visited(n + 1, 0);
  std::vector<char> edge_used(locked_.size(), 0);
  std::vector<ReactionStep> forward;
  auto grow = [&](int root) {
    std::vector<int> queue{root};
    visited[root] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int node = queue[q];
      for (const auto& [next, slot] : adjacent[node]) {
        if (edge_used[slot]) continue;
        edge_used[slot] = 1;
        if (visited[next])
          throw std::invalid_argument("locked element " + gearbox.elements[locked_[slot]].name +
                                      " closes a loop of locked elements: its torque is indeterminate");
        visited[next] = 1;
        queue.push_back(next);
        const ShiftElement& element = gearbox.elements[locked_[slot]];
        const double leaf_sign = next == element.first ? 1.0 : -1.0;
        const double parent_sign = node == element.first ? 1.0 : -1.0;
        forward.push_back({slot, next, leaf_sign, node == ground ? kHousing : node, parent_sign});
      }
    }
  };
  grow(ground);
  for (int i = 0; i < n; ++i)
    if (!visited[i]) grow(i);
  reaction_steps_.assign(forward.rbegin(), forward.rend());
}

void ReducedGearbox::computeDenseMap() {
  for (std::size_t k = 0; k < free_torques_.size(); ++k) {
    auto column = dense_map_.col(static_cast<Eigen::Index>(k));
    column.setZero();
    for (Eigen::SparseMatrix<double>::InnerIterator it(kappa_reduced_, free_torques_[k]); it; ++it)
      column[it.row()] = it.value();
    ldl_.solve(column.data(), column.data(), map_scratch_.data());  // in place: [kappa_r(:,t); 0] -> column
  }
}

KktSolveMethod ReducedGearbox::automaticSolveMethod(int kkt_size, int free_torques, int factor_nonzeros) {
  // The rule and its measurements are described in reduced_gearbox.hpp.
  const long map_entries = static_cast<long>(kkt_size) * free_torques;
  const long ldl_passes = 2L * factor_nonzeros + 4L * kkt_size;
  return map_entries <= kDenseMapCostRatio * ldl_passes && map_entries <= kDenseMapMaxEntries
             ? KktSolveMethod::DenseMap
             : KktSolveMethod::SparseLdl;
}

ReducedGearboxData ReducedGearbox::createData() const {
  const int size = kkt_.rows();
  ReducedGearboxData data;
  data.model = tag_;
  data.rhs = Eigen::VectorXd::Zero(size);
  data.solution = Eigen::VectorXd::Zero(size);
  data.work = Eigen::VectorXd::Zero(size);
  data.body_accelerations = Eigen::VectorXd::Zero(numBodies());
  data.residual = Eigen::VectorXd::Zero(numBodies());
  data.reaction_torques = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(locked_.size()));
  return data;
}

void ReducedGearbox::solve(const Eigen::Ref<const Eigen::VectorXd>& torques, ReducedGearboxData& data) const {
  ATSHIFT_DEBUG_CHECK(data.model == tag_, "ReducedGearboxData made by another ReducedGearbox");
  ATSHIFT_DEBUG_CHECK(torques.size() == numTorques(), "torques: one per shift element");
  if (method_ == KktSolveMethod::DenseMap) {
    // solution = sum_k T_k·M(:, k) over the nonzero torques (open elements usually carry
    // none; the sparse path's right-hand side skips them too), two columns per pass over the
    // solution to halve its loads and stores.
    const Eigen::Index size = data.solution.size();
    double* out = data.solution.data();
    std::fill(out, out + size, 0.0);
    const double* pending = nullptr;
    double pending_value = 0.0;
    const double* column = dense_map_.data();
    for (std::size_t k = 0; k < free_torques_.size(); ++k, column += size) {
      const double value = torques[free_torques_[k]];
      if (value == 0.0) continue;
      if (pending == nullptr) {
        pending = column;
        pending_value = value;
        continue;
      }
      for (Eigen::Index i = 0; i < size; ++i) out[i] += pending_value * pending[i] + value * column[i];
      pending = nullptr;
    }
    if (pending != nullptr)
      for (Eigen::Index i = 0; i < size; ++i) out[i] += pending_value * pending[i];
    const int* reduced_index = reduction_.reduced_index.data();
    for (int i = 0; i < numBodies(); ++i)
      data.body_accelerations[i] = reduced_index[i] == kHousing ? 0.0 : out[reduced_index[i]];
    return;
  }
  data.rhs.setZero();
  for (int t : free_torques_) {
    const double value = torques[t];
    if (value == 0.0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(kappa_reduced_, t); it; ++it)
      data.rhs[it.row()] += it.value() * value;
  }
  ldl_.solve(data.rhs.data(), data.solution.data(), data.work.data());
  for (int i = 0; i < numBodies(); ++i) {
    const int c = reduction_.reduced_index[i];
    data.body_accelerations[i] = c == kHousing ? 0.0 : data.solution[c];
  }
}

void ReducedGearbox::computeReactionTorques(const Eigen::Ref<const Eigen::VectorXd>& torques,
                                   ReducedGearboxData& data) const {
  ATSHIFT_DEBUG_CHECK(data.model == tag_, "ReducedGearboxData made by another ReducedGearbox");
  ATSHIFT_DEBUG_CHECK(torques.size() == numTorques(), "torques: one per shift element");
  const int r = numReduced();
  // residual = I·dw/dt + K·F − kappa_free·T, body by body (9)–(16).
  data.residual = inertia_.cwiseProduct(data.body_accelerations);
  for (int j = 0; j < K_.outerSize(); ++j) {
    const double force = data.solution[r + j];
    for (Eigen::SparseMatrix<double>::InnerIterator it(K_, j); it; ++it)
      data.residual[it.row()] += it.value() * force;
  }
  for (int t = 0; t < kappa_.outerSize(); ++t) {
    if (is_locked_torque_[t] || torques[t] == 0.0) continue;
    for (Eigen::SparseMatrix<double>::InnerIterator it(kappa_, t); it; ++it)
      data.residual[it.row()] -= it.value() * torques[t];
  }
  for (const ReactionStep& step : reaction_steps_) {
    const double tau = data.residual[step.leaf] / step.leaf_sign;
    data.reaction_torques[step.slot] = tau;
    if (step.parent != kHousing) data.residual[step.parent] -= step.parent_sign * tau;
  }
}

void ReducedGearbox::expandSpeeds(const Eigen::Ref<const Eigen::VectorXd>& reduced,
                         Eigen::Ref<Eigen::VectorXd> bodies) const {
  ATSHIFT_DEBUG_CHECK(reduced.size() == numReduced() && bodies.size() == numBodies(), "speeds: r reduced, n bodies");
  for (int i = 0; i < numBodies(); ++i) {
    const int c = reduction_.reduced_index[i];
    bodies[i] = c == kHousing ? 0.0 : reduced[c];
  }
}

void ReducedGearbox::refactorize() {
  ldl_.factorize(kkt_);
  if (method_ == KktSolveMethod::DenseMap) computeDenseMap();
}

}  // namespace atshift
