#pragma once
// Ipopt's KKT systems factorised by a sparse LDL' in the order of the transcription's stages,
// served to Ipopt through its MA27 interface (Ipopt 3.11 loads HSL's routines at run time and
// lets a program set them instead: LSL_setMA27).
//
// Ipopt solves, at every iteration, the augmented system of its primal-dual step (Wächter &
// Biegler 2006, eq. (13)), in this order of its blocks:
//
//     [ W + Σx + δx·I      0         Jc'      Jd'   ] [dx]
//     [      0         Σs + δs·I      0       −I    ] [ds]
//     [     Jc             0       −δc·I       0    ] [dyc]
//     [     Jd            −I          0     −δd·I   ] [dyd]
//
// x the NLP's free variables, s the slacks of its inequality rows d(x) − s = 0, c its equality
// rows. It needs the solution and the inertia (how many pivots are negative: Sylvester's law for
// the factorisation P·K·P' = L·D·L', D diagonal).
//
// Why not MUMPS: the inequality rows of one multiple-shooting interval (its state-only rows at
// the RK4 stage points, multiple_shooting.hpp) all depend on the same few variables, and MUMPS
// amalgamates them into one dense front per interval: for the 1-2 min T at N = 50, some ten
// million flops and 3.5 ms per factorisation, where eliminating each row alone is a rank-one
// update of its interval's block (benchmarks/RESULTS.md, "The KKT factorisation").
//
// The order (kktEliminationOrder), which keeps every pivot away from zero where the system is
// regular, without pivoting:
//   - each slack, then its inequality row, just before the row's first variable: the slack's
//     pivot is Σs + δs > 0, the row's then −δd − 1/(Σs + δs) < 0;
//   - the variables in the NLP's own order (multiple shooting orders them by interval, so the
//     fronts stay within neighbouring intervals);
//   - each equality row just after its last variable: its pivot is then minus a Schur complement
//     of the variables it couples, not the −δc that is zero when Ipopt does not regularise.
// A pivot that is exactly zero (a singular system) is reported as such, and Ipopt regularises
// (δx, δc) as it does with any solver. There is no numerical pivoting, so a system that is
// regular but needs pivoting would be solved inaccurately; Ipopt's iterative refinement measures
// every solve's residual (test_ldl_kkt_solver.cpp checks the solves against dense ones).
//
// The factor lives in Ipopt's own MA27 arrays (A for the values, IW for the structure), so a
// factorisation or a solve keeps no state of its own: solves on several threads do not share
// anything, and there is nothing to free.

#include <vector>

namespace atshift::ocp {

/// The sizes of the augmented system's blocks, which the order needs and the MA27 interface does
/// not carry: the NLP's free variables (Ipopt removes fixed ones), equality and inequality rows.
struct KktBlocks {
  int variables = 0, equalities = 0, inequalities = 0;
  int dimension() const { return variables + 2 * inequalities + equalities; }
};

/// Sets the blocks of the systems the calling thread's Ipopt solve will factorise, for as long as
/// the scope lives (Ipopt calls its linear solver on the thread that runs OptimizeTNLP). A system
/// of another dimension (none is expected) is ordered by approximate minimum degree instead.
class KktBlocksScope {
 public:
  explicit KktBlocksScope(const KktBlocks& blocks);
  ~KktBlocksScope();
  KktBlocksScope(const KktBlocksScope&) = delete;
  KktBlocksScope& operator=(const KktBlocksScope&) = delete;

 private:
  KktBlocks previous_;
};

/// Makes Ipopt's linear_solver "ma27" this factorisation (once per process; idempotent).
void useLdlForIpoptMa27();

/// The elimination order described above for the symmetric matrix of order n whose pattern (both
/// triangles) is the CSC (Ap, Ai): order[k] is the k-th node eliminated.
std::vector<int> kktEliminationOrder(const KktBlocks& blocks, int n, const int* Ap, const int* Ai);

/// The three routines Ipopt calls, as MA27 defines them (Fortran's argument order, 1-based
/// triplets, INFO(1) the flag, INFO(15) the negative pivots), for tests to call as Ipopt does.
namespace ma27 {
void analyse(int* N, int* NZ, const int* IRN, const int* ICN, int* IW, int* LIW, int* IKEEP, int* IW1, int* NSTEPS,
             int* IFLAG, int* ICNTL, double* CNTL, int* INFO, double* OPS);
void factorise(int* N, int* NZ, const int* IRN, const int* ICN, double* A, int* LA, int* IW, int* LIW, int* IKEEP,
               int* NSTEPS, int* MAXFRT, int* IW1, int* ICNTL, double* CNTL, int* INFO);
void solve(int* N, double* A, int* LA, int* IW, int* LIW, double* W, int* MAXFRT, double* RHS, int* IW1, int* NSTEPS,
           int* ICNTL, double* CNTL);
}  // namespace ma27

}  // namespace atshift::ocp
