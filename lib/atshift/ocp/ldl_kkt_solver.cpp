#include "atshift/ocp/ldl_kkt_solver.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>

extern "C" {
#include <camd.h>
#include <ldl.h>
}

// Ipopt 3.11's HSL loader (HSLLoader.h, not installed by Debian): the MA27 routines' signatures,
// Fortran's argument order, and the call that sets them.
extern "C" {
typedef void (*Ma27Analyse)(int* N, int* NZ, const int* IRN, const int* ICN, int* IW, int* LIW, int* IKEEP, int* IW1,
                            int* NSTEPS, int* IFLAG, int* ICNTL, double* CNTL, int* INFO, double* OPS);
typedef void (*Ma27Factorise)(int* N, int* NZ, const int* IRN, const int* ICN, double* A, int* LA, int* IW, int* LIW,
                              int* IKEEP, int* NSTEPS, int* MAXFRT, int* IW1, int* ICNTL, double* CNTL, int* INFO);
typedef void (*Ma27Solve)(int* N, double* A, int* LA, int* IW, int* LIW, double* W, int* MAXFRT, double* RHS,
                          int* IW1, int* NSTEPS, int* ICNTL, double* CNTL);
typedef void (*Ma27Defaults)(int* ICNTL, double* CNTL);
void LSL_setMA27(Ma27Analyse, Ma27Factorise, Ma27Solve, Ma27Defaults);
}

namespace atshift::ocp {
namespace {

KktBlocks& threadBlocks() {
  thread_local KktBlocks blocks;
  return blocks;
}

// MA27's INFO entries that Ipopt reads (Fortran's 1-based INFO(k) is info[k - 1]).
enum Info { kFlag = 0, kError = 1, kRealsNeeded = 4, kIntegersNeeded = 5, kFactorReals = 8, kFactorIntegers = 9,
            kNegativePivots = 14 };
// MA27's flags: 0 success, 1 an index out of range (analysis), -3 / -4 IW / A too small
// (info[kError] says how large), -5 singular.
constexpr int kIndexOutOfRange = 1, kIntegersTooFew = -3, kRealsTooFew = -4, kSingular = -5;

/// The pattern of the matrix in both triangles, as CSC with the triplets' duplicates kept (LDL'
/// sums them): Ap (n + 1) and, where Ai is given, the row indices in triplet order, and where Ax
/// and a are given, the values. `next` is n of workspace. Placing the triplets in the same order
/// at every call puts every value where the analysis put its index.
void scatterTriplets(int n, int nz, const int* irn, const int* icn, int* Ap, int* Ai, int* next, const double* a,
                     double* Ax) {
  std::fill(Ap, Ap + n + 1, 0);
  for (int e = 0; e < nz; ++e) {
    const int i = irn[e] - 1, j = icn[e] - 1;
    ++Ap[j + 1];
    if (i != j) ++Ap[i + 1];
  }
  for (int j = 0; j < n; ++j) Ap[j + 1] += Ap[j];
  if (!Ai) return;
  std::copy(Ap, Ap + n, next);
  for (int e = 0; e < nz; ++e) {
    const int i = irn[e] - 1, j = icn[e] - 1;
    const int p = next[j]++;
    Ai[p] = i;
    if (Ax) Ax[p] = a[e];
    if (i != j) {
      const int q = next[i]++;
      Ai[q] = j;
      if (Ax) Ax[q] = a[e];
    }
  }
}

/// Where the factorisation keeps its arrays. In IW: a header, then P (n), Pinv (n), Lp (n + 1),
/// Parent (n), Lnz (n), Flag (n), Pattern (n), Ap (n + 1), Ai (entries), Li (lnz). In A: the
/// values Ipopt wrote (nz), then Ax (entries), Y (n), D (n), Lx (lnz).
struct Layout {
  enum Header { kN, kLnz, kP, kLp, kLi, kD, kLx, kHeaderSize };
  int n, nz, entries, lnz;
  int P() const { return kHeaderSize; }
  int Pinv() const { return P() + n; }
  int Lp() const { return Pinv() + n; }
  int Parent() const { return Lp() + n + 1; }
  int Lnz() const { return Parent() + n; }
  int Flag() const { return Lnz() + n; }
  int Pattern() const { return Flag() + n; }
  int Ap() const { return Pattern() + n; }
  int Ai() const { return Ap() + n + 1; }
  int Li() const { return Ai() + entries; }
  int integers() const { return Li() + lnz; }
  int Ax() const { return nz; }
  int Y() const { return Ax() + entries; }
  int D() const { return Y() + n; }
  int Lx() const { return D() + n; }
  int reals() const { return Lx() + lnz; }
};

void defaults(int* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
}

}  // namespace

KktBlocksScope::KktBlocksScope(const KktBlocks& blocks) : previous_(threadBlocks()) { threadBlocks() = blocks; }
KktBlocksScope::~KktBlocksScope() { threadBlocks() = previous_; }

namespace ma27 {

// MA27AD: the order and the sizes. IKEEP (3n, kept by Ipopt for the factorisations) receives P,
// the number of entries and lnz.
void analyse(int* N, int* NZ, const int* irn, const int* icn, int*, int*, int* ikeep, int*, int* nsteps, int*, int*,
             double*, int* info, double* ops) {
  const int n = *N, nz = *NZ;
  std::fill(info, info + 20, 0);
  for (int e = 0; e < nz; ++e)
    if (irn[e] < 1 || irn[e] > n || icn[e] < 1 || icn[e] > n) {
      info[kFlag] = kIndexOutOfRange;
      return;
    }
  std::vector<int> Ap(n + 1), next(n);
  scatterTriplets(n, nz, irn, icn, Ap.data(), nullptr, nullptr, nullptr, nullptr);
  std::vector<int> Ai(Ap[n]);
  scatterTriplets(n, nz, irn, icn, Ap.data(), Ai.data(), next.data(), nullptr, nullptr);
  std::vector<int> P = kktEliminationOrder(threadBlocks(), n, Ap.data(), Ai.data());
  if (P.empty()) {  // not the system of the blocks set: approximate minimum degree
    P.resize(n);
    double control[CAMD_CONTROL], camd_info[CAMD_INFO];
    camd_defaults(control);
    camd_order(n, Ap.data(), Ai.data(), P.data(), control, camd_info, nullptr);
  }
  std::vector<int> Pinv(n), Lp(n + 1), Parent(n), Lnz(n), Flag(n);
  ldl_symbolic(n, Ap.data(), Ai.data(), Lp.data(), Parent.data(), Lnz.data(), Flag.data(), P.data(), Pinv.data());
  std::copy(P.begin(), P.end(), ikeep);
  const Layout layout{n, nz, Ap[n], Lp[n]};
  ikeep[n] = layout.entries;
  ikeep[n + 1] = layout.lnz;
  *nsteps = 1;
  info[kRealsNeeded] = layout.reals();
  info[kIntegersNeeded] = layout.integers();
  double flops = 0.0;
  for (int k = 0; k < n; ++k) flops += static_cast<double>(Lnz[k]) * (Lnz[k] + 3);
  *ops = flops;
}

// MA27BD: P·K·P' = L·D·L' into A and IW; the inertia in info[kNegativePivots].
void factorise(int* N, int* NZ, const int* irn, const int* icn, double* A, int* LA, int* IW, int* LIW, int* ikeep, int*,
               int* maxfrt, int*, int*, double*, int* info) {
  const int n = *N, nz = *NZ;
  std::fill(info, info + 20, 0);
  const Layout layout{n, nz, ikeep[n], ikeep[n + 1]};
  if (*LIW < layout.integers()) {
    info[kFlag] = kIntegersTooFew;
    info[kError] = layout.integers();
    return;
  }
  if (*LA < layout.reals()) {
    info[kFlag] = kRealsTooFew;
    info[kError] = layout.reals();
    return;
  }
  int* P = IW + layout.P();
  int* Pinv = IW + layout.Pinv();
  int* Lp = IW + layout.Lp();
  int* Parent = IW + layout.Parent();
  int* Lnz = IW + layout.Lnz();
  int* Flag = IW + layout.Flag();
  int* Ap = IW + layout.Ap();
  int* Ai = IW + layout.Ai();
  std::copy(ikeep, ikeep + n, P);
  scatterTriplets(n, nz, irn, icn, Ap, Ai, Flag, A, A + layout.Ax());
  ldl_symbolic(n, Ap, Ai, Lp, Parent, Lnz, Flag, P, Pinv);
  double* D = A + layout.D();
  const int done = ldl_numeric(n, Ap, Ai, A + layout.Ax(), Lp, Parent, Lnz, IW + layout.Li(), A + layout.Lx(), D,
                               A + layout.Y(), IW + layout.Pattern(), Flag, P, Pinv);
  IW[Layout::kN] = n;
  IW[Layout::kLnz] = layout.lnz;
  IW[Layout::kP] = layout.P();
  IW[Layout::kLp] = layout.Lp();
  IW[Layout::kLi] = layout.Li();
  IW[Layout::kD] = layout.D();
  IW[Layout::kLx] = layout.Lx();
  *maxfrt = n;  // the length of the solve's workspace W
  info[kFactorReals] = n + layout.lnz;
  info[kFactorIntegers] = layout.integers();
  if (done < n) {  // D(done) is exactly zero
    info[kFlag] = kSingular;
    info[kError] = done;
    return;
  }
  int negative = 0;
  for (int k = 0; k < n; ++k) {
    if (!std::isfinite(D[k])) {
      info[kFlag] = kSingular;
      info[kError] = k;
      return;
    }
    negative += D[k] < 0.0;
  }
  info[kNegativePivots] = negative;
}

// MA27CD: x = K⁻¹·rhs in place, W (n) the permuted vector.
void solve(int*, double* A, int*, int* IW, int*, double* W, int*, double* rhs, int*, int*, int*, double*) {
  const int n = IW[Layout::kN];
  int* P = IW + IW[Layout::kP];
  int* Lp = IW + IW[Layout::kLp];
  int* Li = IW + IW[Layout::kLi];
  double* D = A + IW[Layout::kD];
  double* Lx = A + IW[Layout::kLx];
  ldl_perm(n, W, rhs, P);
  ldl_lsolve(n, W, Lp, Li, Lx);
  ldl_dsolve(n, W, D);
  ldl_ltsolve(n, W, Lp, Li, Lx);
  ldl_permt(n, rhs, W, P);
}

}  // namespace ma27

void useLdlForIpoptMa27() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(ma27::analyse, ma27::factorise, ma27::solve, defaults); });
}

std::vector<int> kktEliminationOrder(const KktBlocks& blocks, int n, const int* Ap, const int* Ai) {
  const int nx = blocks.variables, ns = blocks.inequalities, mc = blocks.equalities;
  if (nx < 0 || ns < 0 || mc < 0 || blocks.dimension() != n) return {};
  const int first_slack = nx, first_equality = nx + ns, first_inequality = nx + ns + mc;
  // Keys in units of a quarter of a variable's place: variable i at 4i, slack r and then its row
  // at 4i − 2 (i the row's first variable, ties in the order of the rows), an equality row at
  // 4i + 1 (i its last variable).
  std::vector<std::pair<long, int>> key(n);
  for (int i = 0; i < nx; ++i) key[i] = {4L * i, 0};
  for (int j = first_equality; j < n; ++j) {
    int lo = nx, hi = -1;
    for (int p = Ap[j]; p < Ap[j + 1]; ++p)
      if (Ai[p] < nx) lo = std::min(lo, Ai[p]), hi = std::max(hi, Ai[p]);
    if (j < first_inequality) {
      key[j] = {4L * hi + 1, j};
    } else {
      const int row = j - first_inequality, slack = first_slack + row;
      bool paired = false;  // Ipopt's −I between the row and its slack
      for (int p = Ap[slack]; p < Ap[slack + 1]; ++p) {
        if (Ai[p] == j) paired = true;
        else if (Ai[p] != slack) return {};  // not the structure described above
      }
      if (!paired) return {};
      key[slack] = {4L * lo - 2, 2 * row};
      key[j] = {4L * lo - 2, 2 * row + 1};
    }
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  return order;
}

}  // namespace atshift::ocp
