#pragma once
// Sparse LDL' factorisation of a symmetric matrix (SuiteSparse LDL), ordered by CAMD with
// a constraint on the order of the rows.
//
// Why LDL' on the whole KKT matrix of (17), and why the ordering constraint:
// the matrix [I K; K' 0] is symmetric indefinite, and LDL' without pivoting can meet a zero
// pivot when a constraint row (zero diagonal) is eliminated before the bodies it couples.
// CAMD orders every row of group 0 (the bodies) before any row of group 1 (the tooth-force
// rows), each group by approximate minimum degree. Eliminating the bodies first leaves pivots
// J_i > 0 (I is diagonal), and then the Schur complement −K'·I⁻¹·K, negative definite
// whenever K has full column rank: every pivot exists. The alternative, a Cholesky
// factorisation of the SPD Schur complement K'·I⁻¹·K with CHOLMOD, needs the products with
// I⁻¹ and K around every solve; LDL' of the whole matrix returns the accelerations and the
// tooth forces of (18) in one solve, and LDL's solve routines work in caller-owned arrays,
// so a solve allocates nothing.
//
// analyze() does the ordering and symbolic factorisation (once per sparsity pattern),
// factorize() the numeric factorisation (again whenever values change), solve() the
// triangular solves for one right-hand side.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

namespace atshift {

class SparseLdl {
 public:
  /// `matrix` holds both triangles (CSC, compressed); group[i] is 0 or 1 as above.
  void analyze(const Eigen::SparseMatrix<double>& matrix, const std::vector<int>& group);
  /// Throws std::runtime_error naming the pivot when one is zero, not finite, or negligible
  /// next to its own row's scale before elimination: J_i for a body row, and for a tooth-force
  /// row j the Schur diagonal s_j = sum_i K_ij²/J_i, which bounds that row's pivot (the Schur
  /// complement is semi-definite), so that a pivot below 1e-13·s_j is round-off of a zero. (A
  /// single threshold relative to the largest pivot mixes inertias with inverse inertias: it
  /// called a gearbox with a 1e-6 kg·m² sun gear singular, a fuzz finding.)
  void factorize(const Eigen::SparseMatrix<double>& matrix);
  /// x = A⁻¹ b; x and b may be the same array. `work` must hold size() doubles.
  void solve(const double* b, double* x, double* work) const;

  int size() const { return n_; }
  int factorNonzeros() const { return n_ == 0 ? 0 : Lp_[n_]; }
  const std::vector<double>& pivots() const { return D_; }

 private:
  int n_ = 0;
  std::vector<int> Ap_, Ai_;  // pattern copy (LDL's API takes non-const pointers)
  std::vector<double> Ax_;
  std::vector<int> Lp_, Parent_, Lnz_, Flag_, P_, Pinv_, Li_, Pattern_;
  std::vector<int> group_;                 // group of each original row
  std::vector<double> diagonal_, scale_;   // per row, for the singularity test
  std::vector<double> Lx_, D_, Y_;
};

}  // namespace atshift
