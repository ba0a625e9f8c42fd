#include "atshift/ocp/ipopt_solver.hpp"
#include "atshift/ocp/ldl_kkt_solver.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpIpoptData.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "atshift/core/thread_cpu_clock.hpp"
#include "atshift/ocp/ipopt_tnlp_internal.hpp"

namespace atshift::ocp {

const char* toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::Optimal: return "optimal";
    case SolveStatus::AcceptableLevel: return "acceptable";
    case SolveStatus::LocalInfeasibility: return "local_infeasibility";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::MaximumIterations: return "iteration_limit";
    case SolveStatus::MaximumTime: return "time_limit";
    case SolveStatus::Interrupted: return "interrupted";
    case SolveStatus::NumericalFailure: return "numerical_failure";
    case SolveStatus::InvalidProblem: return "invalid_problem";
    case SolveStatus::AtArtificialBound: return "at_artificial_bound";
  }
  return "unknown";
}

namespace internal {

using Ipopt::Index;
using Ipopt::Number;

namespace {
// Ipopt asks for a sparsity pattern once, with values == nullptr: the Nlp's triplets as they are.
void copyPattern(const std::vector<int>& rows, const std::vector<int>& cols, Index nele, Index* iRow, Index* jCol) {
  for (Index k = 0; k < nele; ++k) {
    iRow[k] = rows[k];
    jCol[k] = cols[k];
  }
}

// An Nlp evaluation that throws (a model outside its domain) is a failed evaluation, which
// Ipopt answers by cutting the step back.
template <class Evaluation>
bool evaluated(Evaluation&& evaluation) {
  try {
    evaluation();
  } catch (const std::exception&) {
    return false;
  }
  return true;
}
}  // namespace

IpoptAdapter::IpoptAdapter(Nlp& nlp, const Eigen::VectorXd& w0, const IpoptOptions& options, const SolverResult* warm)
    : nlp_(nlp), w0_(w0), options_(options), warm_(warm), cpu_start_(threadCpuSeconds()) {
  scale_.resize(nlp.numVariables());
  nlp.variableScale(scale_);
  for (int i = 0; i < scale_.size(); ++i)
    if (!(scale_[i] > 0.0) || !std::isfinite(scale_[i])) scale_[i] = 1.0;
  w_.resize(nlp.numVariables());
  lambda_.resize(nlp.numConstraints());
}

const Eigen::VectorXd& IpoptAdapter::unscaled(const Number* x) {
  for (int i = 0; i < w_.size(); ++i) w_[i] = x[i] * scale_[i];
  return w_;
}

bool IpoptAdapter::get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) {
  n = nlp_.numVariables();
  m = nlp_.numConstraints();
  nnz_jac = static_cast<Index>(nlp_.jacobianRows().size());
  nnz_h = static_cast<Index>(nlp_.hessianRows().size());
  style = C_STYLE;
  return true;
}

bool IpoptAdapter::get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) {
  Eigen::Map<Eigen::VectorXd> wl(x_l, n), wu(x_u, n), gl(g_l, m), gu(g_u, m);
  nlp_.bounds(wl, wu, gl, gu);
  for (int i = 0; i < n; ++i) {
    wl[i] = std::isfinite(wl[i]) ? wl[i] / scale_[i] : -2e19;
    wu[i] = std::isfinite(wu[i]) ? wu[i] / scale_[i] : 2e19;
  }
  for (int j = 0; j < m; ++j) {
    if (!std::isfinite(gl[j])) gl[j] = -2e19;
    if (!std::isfinite(gu[j])) gu[j] = 2e19;
  }
  return true;
}

bool IpoptAdapter::get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U, Index m,
                                      bool init_lambda, Number* lambda) {
  const bool warm = warm_ && options_.warm_start;
  if (init_x) {
    const Eigen::VectorXd& start = warm ? warm_->primal : w0_;
    for (int i = 0; i < n; ++i) x[i] = start[i] / scale_[i];
  }
  if (init_z) {
    if (!warm) return false;
    for (int i = 0; i < n; ++i) {  // bound multipliers scale with the variable: z̃ = s·z
      z_L[i] = warm_->lower_bound_multipliers[i] * scale_[i];
      z_U[i] = warm_->upper_bound_multipliers[i] * scale_[i];
    }
  }
  if (init_lambda) {
    if (!warm) return false;
    for (int j = 0; j < m; ++j) lambda[j] = warm_->constraint_multipliers[j];
  }
  return true;
}

bool IpoptAdapter::eval_f(Index, const Number* x, bool, Number& obj) {
  Timer timer(*this);
  return evaluated([&] { obj = nlp_.objective(unscaled(x)); }) && std::isfinite(obj);
}

bool IpoptAdapter::eval_grad_f(Index n, const Number* x, bool, Number* grad) {
  Timer timer(*this);
  Eigen::Map<Eigen::VectorXd> g(grad, n);
  if (!evaluated([&] { nlp_.objectiveGradient(unscaled(x), g); })) return false;
  g.array() *= scale_.array();
  return g.allFinite();
}

bool IpoptAdapter::eval_g(Index, const Number* x, bool, Index m, Number* g) {
  Timer timer(*this);
  Eigen::Map<Eigen::VectorXd> values(g, m);
  return evaluated([&] { nlp_.constraints(unscaled(x), values); }) && values.allFinite();
}

bool IpoptAdapter::eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* iRow, Index* jCol, Number* values) {
  Timer timer(*this);
  const std::vector<int>& cols = nlp_.jacobianCols();
  if (values == nullptr) {
    copyPattern(nlp_.jacobianRows(), cols, nele, iRow, jCol);
    return true;
  }
  Eigen::Map<Eigen::VectorXd> v(values, nele);
  if (!evaluated([&] { nlp_.jacobianValues(unscaled(x), v); })) return false;
  for (Index k = 0; k < nele; ++k) v[k] *= scale_[cols[k]];
  return v.allFinite();
}

bool IpoptAdapter::eval_h(Index, const Number* x, bool, Number obj_factor, Index m, const Number* lambda, bool, Index nele,
                          Index* iRow, Index* jCol, Number* values) {
  Timer timer(*this);
  const std::vector<int>& rows = nlp_.hessianRows();
  const std::vector<int>& cols = nlp_.hessianCols();
  if (values == nullptr) {
    copyPattern(rows, cols, nele, iRow, jCol);
    return true;
  }
  for (Index j = 0; j < m; ++j) lambda_[j] = lambda[j];
  Eigen::Map<Eigen::VectorXd> v(values, nele);
  if (!evaluated([&] { nlp_.hessianValues(unscaled(x), obj_factor, lambda_, v); })) return false;
  for (Index k = 0; k < nele; ++k) v[k] *= scale_[rows[k]] * scale_[cols[k]];
  return v.allFinite();
}

void IpoptAdapter::finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                                     const Number* z_U, Index m, const Number*, const Number* lambda, Number obj,
                                     const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities* ip_cq) {
  using Ipopt::SolverReturn;
  switch (status) {
    case Ipopt::SUCCESS: result_.status = SolveStatus::Optimal; break;
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: result_.status = SolveStatus::AcceptableLevel; break;
    case Ipopt::LOCAL_INFEASIBILITY: result_.status = SolveStatus::LocalInfeasibility; break;
    case Ipopt::MAXITER_EXCEEDED: result_.status = SolveStatus::MaximumIterations; break;
    case Ipopt::CPUTIME_EXCEEDED: result_.status = SolveStatus::MaximumTime; break;
    case Ipopt::USER_REQUESTED_STOP:
      result_.status = diverged_      ? SolveStatus::NumericalFailure
                       : out_of_time_ ? SolveStatus::MaximumTime
                                      : SolveStatus::Interrupted;
      break;
    case Ipopt::TOO_FEW_DEGREES_OF_FREEDOM:
    case Ipopt::INVALID_NUMBER_DETECTED:
    case Ipopt::INVALID_OPTION: result_.status = SolveStatus::InvalidProblem; break;
    default: result_.status = SolveStatus::NumericalFailure; break;
  }
  result_.primal.resize(n);
  result_.lower_bound_multipliers.resize(n);
  result_.upper_bound_multipliers.resize(n);
  for (Index i = 0; i < n; ++i) {
    result_.primal[i] = x[i] * scale_[i];
    result_.lower_bound_multipliers[i] = z_L[i] / scale_[i];
    result_.upper_bound_multipliers[i] = z_U[i] / scale_[i];
  }
  result_.constraint_multipliers = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  result_.objective = obj;
  if (ip_cq) result_.constraint_violation = ip_cq->unscaled_curr_nlp_constraint_violation(Ipopt::NORM_MAX);
}

bool IpoptAdapter::intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr, Number inf_du,
                                         Number, Number, Number regularization_size, Number, Number, Index,
                                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) {
  result_.iterations = iter;
  if (options_.on_iteration) options_.on_iteration(IterationReport{iter, obj_value, inf_pr, inf_du, regularization_size});
  if (options_.stop_requested && options_.stop_requested()) {
    stopped_ = true;
    return false;
  }
  if (threadCpuSeconds() - cpu_start_ > options_.max_cpu_time) {
    out_of_time_ = true;
    return false;
  }
  diverging_run_ = inf_du > options_.diverging_dual_infeasibility ? diverging_run_ + 1 : 0;
  if (diverging_run_ >= options_.diverging_iterations) {
    diverged_ = true;
    return false;
  }
  return true;
}

}  // namespace internal

std::string checkIpoptOptionsFile(const std::string& path) {
  std::ifstream in(path);
  if (path.empty() || !in) return "cannot read '" + path + "'";
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  // Ipopt prints its complaint about a bad option to its console journal; keep it quiet and
  // report only whether the file was accepted.
  app->Jnlst()->DeleteAllJournals();
  if (app->Initialize(in) != Ipopt::Solve_Succeeded) return "Ipopt rejects an option in '" + path + "'";
  return "";
}

namespace {

/// The blocks of the augmented systems Ipopt builds for `nlp`: it removes the fixed variables
/// (fixed_variable_treatment make_parameter, its default) and gives every row with equal bounds
/// to c, every other to d.
KktBlocks kktBlocksOf(const Nlp& nlp) {
  const int n = nlp.numVariables(), m = nlp.numConstraints();
  Eigen::VectorXd w_lower(n), w_upper(n), g_lower(m), g_upper(m);
  nlp.bounds(w_lower, w_upper, g_lower, g_upper);
  KktBlocks blocks;
  blocks.variables = static_cast<int>((w_lower.array() != w_upper.array()).count());
  blocks.equalities = static_cast<int>((g_lower.array() == g_upper.array()).count());
  blocks.inequalities = m - blocks.equalities;
  return blocks;
}

SolverResult solveOnce(Nlp& nlp, const Eigen::VectorXd& w0, const IpoptOptions& options, const SolverResult* warm) {
  const auto start = std::chrono::steady_clock::now();
  Ipopt::SmartPtr<internal::IpoptAdapter> adapter = new internal::IpoptAdapter(nlp, w0, options, warm);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetNumericValue("acceptable_tol", options.acceptable_tolerance);
  app->Options()->SetStringValue("mu_strategy", options.mu_strategy);
  app->Options()->SetStringValue("mu_oracle", options.mu_oracle);
  app->Options()->SetNumericValue("mu_min", options.mu_min);
  app->Options()->SetNumericValue("obj_scaling_factor", nlp.objectiveScale());
  app->Options()->SetStringValue("hessian_approximation", "exact");
  app->Options()->SetIntegerValue("mumps_pivot_order", options.mumps_ordering);
  app->Options()->SetNumericValue("mumps_pivtol", options.mumps_pivot_tolerance);
  app->Options()->SetIntegerValue("mumps_mem_percent", options.mumps_mem_percent);
  if (options.linear_solver == LinearSolver::Ldl) {
    useLdlForIpoptMa27();
    app->Options()->SetStringValue("linear_solver", "ma27");
    app->Options()->SetStringValue("linear_system_scaling", "none");
    // The analysis says exactly what the factorisation needs (ldl_kkt_solver.cpp).
    app->Options()->SetNumericValue("ma27_liw_init_factor", 1.0);
    app->Options()->SetNumericValue("ma27_la_init_factor", 1.0);
  }
  app->Options()->SetNumericValue("max_hessian_perturbation", options.max_hessian_perturbation);
  if (options.warm_start && warm) {
    app->Options()->SetStringValue("warm_start_init_point", "yes");
    app->Options()->SetNumericValue("warm_start_bound_push", 1e-9);
    app->Options()->SetNumericValue("warm_start_mult_bound_push", 1e-9);
    app->Options()->SetNumericValue("mu_init", 1e-6);
  }
  SolverResult result;
  // Initialize("") reads no file; Initialize() would read ./ipopt.opt when there is one.
  if (app->Initialize(options.options_file) != Ipopt::Solve_Succeeded) {
    result.status = SolveStatus::InvalidProblem;
    result.solver_message = "Ipopt failed to initialise (options file '" + options.options_file + "')";
    return result;
  }
  // The LDL' order needs the sizes of the blocks, which the MA27 interface does not carry.
  const KktBlocksScope blocks(options.linear_solver == LinearSolver::Ldl ? kktBlocksOf(nlp) : KktBlocks{});
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(adapter));
  result = adapter->result();
  result.solver_message = "Ipopt return status " + std::to_string(static_cast<int>(status));
  if (adapter->abandonedAsDiverging()) {
    char text[160];
    std::snprintf(text, sizeof text, "; abandoned: dual infeasibility above %g for %d iterations in a row",
                  options.diverging_dual_infeasibility, options.diverging_iterations);
    result.solver_message += text;
  }
  if (result.primal.size() == 0) {  // Ipopt stopped before finalize_solution (an exception inside)
    result.status = SolveStatus::NumericalFailure;
    result.primal = w0;
  }
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.cpu_time = threadCpuSeconds() - adapter->cpuStart();
  return result;
}

/// What a solve with the LDL' factorisation may owe to its lack of pivoting.
bool worthAnotherFactorisation(SolveStatus status) {
  return status == SolveStatus::NumericalFailure || status == SolveStatus::LocalInfeasibility;
}

}  // namespace

SolverResult solveWithIpopt(Nlp& nlp, const Eigen::VectorXd& w0, const IpoptOptions& options, const SolverResult* warm) {
  if (w0.size() != nlp.numVariables()) throw std::invalid_argument("solveWithIpopt: w0 has the wrong size");
  SolverResult first = solveOnce(nlp, w0, options, warm);
  if (options.linear_solver != LinearSolver::Ldl || !worthAnotherFactorisation(first.status)) return first;
  IpoptOptions again = options;
  again.linear_solver = LinearSolver::Mumps;
  again.max_cpu_time = options.max_cpu_time - first.cpu_time;
  if (again.max_cpu_time <= 0.0) return first;
  SolverResult second = solveOnce(nlp, w0, again, warm);
  second.solver_message += std::string("; solved again with MUMPS after LDL' ended with ") + toString(first.status);
  second.iterations += first.iterations;
  second.wall_time += first.wall_time;
  second.cpu_time += first.cpu_time;
  second.callback_time += first.callback_time;
  second.callback_calls += first.callback_calls;
  return second;
}

}  // namespace atshift::ocp
