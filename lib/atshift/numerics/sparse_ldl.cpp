#include "atshift/numerics/sparse_ldl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

extern "C" {
#include <camd.h>
#include <ldl.h>
}

namespace atshift {

namespace {
void copyPattern(const Eigen::SparseMatrix<double>& matrix, std::vector<int>& Ap,
                 std::vector<int>& Ai, std::vector<double>& Ax) {
  if (!matrix.isCompressed()) throw std::invalid_argument("SparseLdl: matrix must be compressed");
  const int n = static_cast<int>(matrix.cols());
  Ap.assign(matrix.outerIndexPtr(), matrix.outerIndexPtr() + n + 1);
  Ai.assign(matrix.innerIndexPtr(), matrix.innerIndexPtr() + matrix.nonZeros());
  Ax.assign(matrix.valuePtr(), matrix.valuePtr() + matrix.nonZeros());
}
}  // namespace

void SparseLdl::analyze(const Eigen::SparseMatrix<double>& matrix, const std::vector<int>& group) {
  if (matrix.rows() != matrix.cols() || static_cast<Eigen::Index>(group.size()) != matrix.rows())
    throw std::invalid_argument("SparseLdl::analyze: square matrix and one group per row expected");
  n_ = static_cast<int>(matrix.cols());
  group_ = group;
  diagonal_.assign(n_, 0.0);
  scale_.assign(n_, 0.0);
  copyPattern(matrix, Ap_, Ai_, Ax_);
  P_.assign(n_, 0);
  Pinv_.assign(n_, 0);
  double control[CAMD_CONTROL];
  double info[CAMD_INFO];
  camd_defaults(control);
  const int status = camd_order(n_, Ap_.data(), Ai_.data(), P_.data(), control, info, group.data());
  if (status != CAMD_OK && status != CAMD_OK_BUT_JUMBLED)
    throw std::runtime_error("SparseLdl::analyze: CAMD ordering failed with status " +
                             std::to_string(status));
  Lp_.assign(n_ + 1, 0);
  Parent_.assign(n_, 0);
  Lnz_.assign(n_, 0);
  Flag_.assign(n_, 0);
  ldl_symbolic(n_, Ap_.data(), Ai_.data(), Lp_.data(), Parent_.data(), Lnz_.data(), Flag_.data(),
               P_.data(), Pinv_.data());
  Li_.assign(std::max(1, Lp_[n_]), 0);
  Lx_.assign(std::max(1, Lp_[n_]), 0.0);
  D_.assign(n_, 0.0);
  Y_.assign(n_, 0.0);
  Pattern_.assign(n_, 0);
}

void SparseLdl::factorize(const Eigen::SparseMatrix<double>& matrix) {
  if (matrix.cols() != n_ || matrix.nonZeros() != static_cast<Eigen::Index>(Ai_.size()))
    throw std::invalid_argument("SparseLdl::factorize: pattern differs from the analysed one");
  std::copy(matrix.valuePtr(), matrix.valuePtr() + matrix.nonZeros(), Ax_.begin());
  const int done = ldl_numeric(n_, Ap_.data(), Ai_.data(), Ax_.data(), Lp_.data(), Parent_.data(),
                               Lnz_.data(), Li_.data(), Lx_.data(), D_.data(), Y_.data(),
                               Pattern_.data(), Flag_.data(), P_.data(), Pinv_.data());
  if (done != n_)
    throw std::runtime_error("SparseLdl::factorize: zero pivot at position " + std::to_string(done));
  // Each row's scale before elimination (see the header): body rows their diagonal, the
  // tooth-force rows the Schur diagonal sum_i A_ij^2 / A_ii over the body rows i.
  std::vector<double>& diagonal = diagonal_;  // sized by analyze(): factorize allocates nothing
  std::vector<double>& scale = scale_;
  std::fill(diagonal.begin(), diagonal.end(), 0.0);
  std::fill(scale.begin(), scale.end(), 0.0);
  for (int j = 0; j < n_; ++j)
    for (int p = Ap_[j]; p < Ap_[j + 1]; ++p)
      if (Ai_[p] == j) diagonal[j] = Ax_[p];
  for (int j = 0; j < n_; ++j) {
    if (group_[j] == 0) {
      scale[j] = std::abs(diagonal[j]);
      continue;
    }
    for (int p = Ap_[j]; p < Ap_[j + 1]; ++p)
      if (group_[Ai_[p]] == 0 && diagonal[Ai_[p]] != 0.0) scale[j] += Ax_[p] * Ax_[p] / std::abs(diagonal[Ai_[p]]);
  }
  for (int k = 0; k < n_; ++k) {  // D_[k] is the pivot of original row P_[k]
    if (!std::isfinite(D_[k]))
      throw std::runtime_error("SparseLdl::factorize: pivot " + std::to_string(k) + " is not finite");
    if (std::abs(D_[k]) <= 1e-13 * scale[P_[k]])
      throw std::runtime_error("SparseLdl::factorize: pivot " + std::to_string(k) +
                               " is negligible: the matrix is singular");
  }
}

void SparseLdl::solve(const double* b, double* x, double* work) const {
  // LDL's C API takes non-const pointers but reads the factor only.
  int* Lp = const_cast<int*>(Lp_.data());
  int* Li = const_cast<int*>(Li_.data());
  double* Lx = const_cast<double*>(Lx_.data());
  double* D = const_cast<double*>(D_.data());
  int* P = const_cast<int*>(P_.data());
  ldl_perm(n_, work, const_cast<double*>(b), P);
  ldl_lsolve(n_, work, Lp, Li, Lx);
  ldl_dsolve(n_, work, D);
  ldl_ltsolve(n_, work, Lp, Li, Lx);
  ldl_permt(n_, x, work, P);
}

}  // namespace atshift
