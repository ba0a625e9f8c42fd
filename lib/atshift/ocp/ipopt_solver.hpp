#pragma once
// Solving an Nlp with Ipopt (Debian's 3.11, MUMPS), exact first and second derivatives.
//
// The adapter (ipopt_tnlp_internal.hpp) scales every variable by the Nlp's typical
// magnitudes (w = scale ⊙ w̃, so Ipopt iterates on O(1) numbers) and lets Ipopt's
// gradient-based scaling handle objective and constraints.

#include <functional>
#include <limits>
#include <string>

#include "atshift/ocp/nlp.hpp"
#include "atshift/ocp/solver_result.hpp"

namespace atshift::ocp {

struct IterationReport {
  int iteration = 0;
  double objective = 0.0, primal_infeasibility = 0.0, dual_infeasibility = 0.0;
  double regularization = 0.0;  ///< the Hessian regularisation δ of the iteration's step (0: none)
};

enum class LinearSolver { Ldl, Mumps };

struct IpoptOptions {
  int print_level = 0;          ///< Ipopt's own log level (0 silent … 12)
  int max_iterations = 3000;
  double tolerance = 1e-8;
  double acceptable_tolerance = 1e-6;
  /// The solving thread's CPU seconds (threadCpuSeconds): the solve stops at the first
  /// iteration past it with SolveStatus::MaximumTime. Counted on the thread's own clock, not by
  /// Ipopt's max_cpu_time, which counts the whole process.
  double max_cpu_time = 1e6;
  std::string mu_strategy = "adaptive";
  /// How the adaptive strategy picks mu: Ipopt's quality function or Mehrotra's "probing".
  /// The quality function took far fewer iterations over the min-T runs of `atshift sweep`
  /// (benchmarks/RESULTS.md, "Solver settings").
  std::string mu_oracle = "quality-function";
  /// Floor of the barrier parameter (Ipopt's default 1e-11). A min-T shift ends on degenerate
  /// bounds (controls that do not move the duration); with mu at 1e-11 the last iterations
  /// crawl along them with steps cut to a few percent. 1e-10 took the fewest iterations of the
  /// three floors measured (benchmarks/RESULTS.md, "Solver settings") and is still well below
  /// the tolerance.
  double mu_min = 1e-10;
  /// MUMPS's fill-reducing ordering (Ipopt's mumps_pivot_order): 0 AMD, 2 AMF, 5 METIS,
  /// 7 MUMPS's automatic choice. AMD by default: the KKT matrices of multiple shooting are
  /// banded, which AMD orders well, while the automatic choice picked at large N an ordering
  /// whose time per iteration grows faster than N (benchmarks/RESULTS.md, "Solver settings").
  int mumps_ordering = 0;
  /// MUMPS's threshold for numerical pivoting (Ipopt's mumps_pivtol; its default 1e-6, and it
  /// raises it towards mumps_pivtolmax when a solve looks inaccurate). 0 turns the pivoting off.
  double mumps_pivot_tolerance = 1e-6;
  /// The sparse factorisation of Ipopt's KKT systems: MUMPS, Ipopt's own, or LDL' in the order
  /// of the transcription's stages (ldl_kkt_solver.hpp, through Ipopt's MA27 interface). MUMPS
  /// amalgamates the rows of an interval into dense fronts; LDL' factorises the 1-2 min T's
  /// systems in a fraction of its time to the same optimum (benchmarks/RESULTS.md, "The KKT
  /// factorisation"), but without pivoting: a handful of the test suite's hardest solves take
  /// another path with it, so MUMPS stays the default until those are settled; the CMake option
  /// ATSHIFT_LDL_KKT makes LDL' the default of a build. The mumps_ settings apply to MUMPS only.
#ifdef ATSHIFT_LDL_KKT
  LinearSolver linear_solver = LinearSolver::Ldl;
#else
  LinearSolver linear_solver = LinearSolver::Mumps;
#endif
  /// Head room MUMPS allocates beyond its own estimate of a factorisation's workspace, in
  /// percent (Ipopt's mumps_mem_percent). MUMPS allocates the workspace afresh at every
  /// factorisation, and Ipopt doubles the head room and factorises again whenever it runs short;
  /// the factors, and so every iterate, do not depend on it (test_kkt_factorisations.cpp).
  /// Ipopt's default of 1000 (eleven times the estimate) in a normal build: glibc maps an
  /// allocation that large afresh and clears only the pages MUMPS touches, which measured faster
  /// than smaller head rooms served from the heap. Under AddressSanitizer every large allocation
  /// is mapped and its whole shadow written on allocation and on release, so there 100: a fifth
  /// less time per solve (benchmarks/RESULTS.md, "MUMPS's workspace").
#ifdef ATSHIFT_SANITIZED
  int mumps_mem_percent = 100;
#else
  int mumps_mem_percent = 1000;
#endif
  /// The largest Hessian regularisation Ipopt may add to correct the inertia of its KKT system
  /// (its max_hessian_perturbation, default 1e20). Past it, Ipopt's step computation fails and it
  /// enters its restoration phase instead of taking a step from a system regularised that far,
  /// whose factorisation, with delayed pivots, can fill MUMPS's workspace again and again.
  double max_hessian_perturbation = 1e20;
  bool warm_start = false;      ///< start from `warm` primal and duals
  /// An Ipopt options file read after the settings above (and so overriding them), or empty for
  /// none. Ipopt by itself reads `ipopt.opt` from the working directory whenever one is there:
  /// a stray file would silently change every result, so a file is read only when named here.
  std::string options_file;
  std::function<void(const IterationReport&)> on_iteration;
  /// Polled every iteration; returning true stops the solve (status Interrupted).
  std::function<bool()> stop_requested;
  /// A solve whose dual infeasibility (Ipopt's inf_du, scaled) stays above this for
  /// `diverging_iterations` iterations in a row is abandoned as NumericalFailure: its
  /// multipliers are diverging (no bounded ones fit the active constraints near the iterate),
  /// Ipopt's Hessian regularisation grows to 1e10 and more, and MUMPS's fill with it, so that
  /// each further iteration costs tens of times a healthy one and rarely leads anywhere. The
  /// default (infinity) never abandons.
  double diverging_dual_infeasibility = std::numeric_limits<double>::infinity();
  int diverging_iterations = 10;
};

/// Empty when `path` is a readable Ipopt options file whose every option Ipopt accepts;
/// otherwise what is wrong with it (for the caller to report against its own input).
std::string checkIpoptOptionsFile(const std::string& path);

/// Solves from w0 (or from warm when options.warm_start and warm is given). With
/// LinearSolver::Ldl, a solve that ends in a numerical failure or at a local infeasibility is
/// solved again with MUMPS from the same start (an LDL' without pivoting
/// can meet a system that needs pivoting); the result is the second solve's, with both solves'
/// iterations and times, and its message says so.
SolverResult solveWithIpopt(Nlp& nlp, const Eigen::VectorXd& w0, const IpoptOptions& options,
                            const SolverResult* warm = nullptr);

}  // namespace atshift::ocp
