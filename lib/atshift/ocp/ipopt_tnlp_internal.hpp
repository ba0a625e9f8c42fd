#pragma once
// Internal: the thin Ipopt TNLP adapter behind solveWithIpopt. Not part of the public API.
//
// Ipopt's variables are the Nlp's divided by their typical magnitudes: x_ipopt = w / s.
// Hence grad_ipopt = s ⊙ ∇f, J_ipopt(i, j) = J(i, j)·s_j, H_ipopt(i, j) = s_i·H(i, j)·s_j.
// Sparsity is passed when values == nullptr; values are filled from the Nlp in the same
// triplet order. The Nlp itself caches by w, so Ipopt's new_x flag is not needed here.

#include <IpTNLP.hpp>
#include <chrono>

#include "atshift/ocp/ipopt_solver.hpp"

namespace atshift::ocp::internal {

class IpoptAdapter : public Ipopt::TNLP {
 public:
  IpoptAdapter(Nlp& nlp, const Eigen::VectorXd& w0, const IpoptOptions& options, const SolverResult* warm);

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override;
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override;
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                          Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda) override;
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number& obj) override;
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number* grad) override;
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Number* g) override;
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Index m, Ipopt::Index nele,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override;
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool new_x, Ipopt::Number obj_factor, Ipopt::Index m,
              const Ipopt::Number* lambda, bool new_lambda, Ipopt::Index nele, Ipopt::Index* iRow,
              Ipopt::Index* jCol, Ipopt::Number* values) override;
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                         const Ipopt::Number* g, const Ipopt::Number* lambda, Ipopt::Number obj,
                         const Ipopt::IpoptData* ip_data, Ipopt::IpoptCalculatedQuantities* ip_cq) override;
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj_value,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu, Ipopt::Number d_norm,
                             Ipopt::Number regularization_size, Ipopt::Number alpha_du, Ipopt::Number alpha_pr,
                             Ipopt::Index ls_trials, const Ipopt::IpoptData* ip_data,
                             Ipopt::IpoptCalculatedQuantities* ip_cq) override;

  SolverResult& result() { return result_; }
  bool stoppedByRequest() const { return stopped_; }
  /// Stopped because the dual infeasibility diverged (IpoptOptions::diverging_dual_infeasibility).
  bool abandonedAsDiverging() const { return diverged_; }
  /// threadCpuSeconds() when the solve began (what IpoptOptions::max_cpu_time counts from).
  double cpuStart() const { return cpu_start_; }

 private:
  const Eigen::VectorXd& unscaled(const Ipopt::Number* x);
  struct Timer {
    explicit Timer(IpoptAdapter& a) : adapter(a), start(std::chrono::steady_clock::now()) {}
    ~Timer() {
      adapter.result_.callback_time += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      ++adapter.result_.callback_calls;
    }
    IpoptAdapter& adapter;
    std::chrono::steady_clock::time_point start;
  };

  Nlp& nlp_;
  const Eigen::VectorXd& w0_;
  const IpoptOptions& options_;
  const SolverResult* warm_;
  Eigen::VectorXd scale_, w_, lambda_;
  SolverResult result_;
  bool stopped_ = false;
  bool diverged_ = false;
  bool out_of_time_ = false;  // past IpoptOptions::max_cpu_time
  const double cpu_start_;    // threadCpuSeconds() when the solve began
  int diverging_run_ = 0;  // consecutive iterations above the divergence threshold
};

}  // namespace atshift::ocp::internal
