#pragma once
// StageFunction: the one thing an optimal-control problem needs from a model.
//
// A vector function of the state x (nx) and control u (nu)
//     h(x, u) = [ f(x, u) ; y(x, u) ]        (nh = nx + ny values)
// whose first nx entries are the dynamics dx/dt = f(x, u) and the rest any outputs the
// problem constrains or integrates (path constraints, objective integrands). Implementations
// give the values, the Jacobian dh/d[x; u], and the Hessian with respect to [x; u] of a
// weighted sum w'h. The OCP layer knows nothing else about the model: no gearbox types here.
//
// Evaluation must allocate nothing; all buffers live in the StageData the function makes.

#include <Eigen/Core>
#include <memory>

#include "atshift/core/debug_check.hpp"

namespace atshift::ocp {

/// Buffers of one evaluation; implementations derive from it to keep their own.
struct StageData {
  virtual ~StageData() = default;
  Eigen::VectorXd values;    ///< h, size nh
  Eigen::MatrixXd jacobian;  ///< nh × (nx+nu)
  Eigen::MatrixXd hessian;   ///< (nx+nu) × (nx+nu), of w'h
  ModelTag function;         ///< the StageFunction that made it (its createData sets it; debug checks)
};

class StageFunction {
 public:
  virtual ~StageFunction() = default;
  virtual int nx() const = 0;
  virtual int nu() const = 0;
  virtual int nh() const = 0;
  /// The buffers of one evaluation: h, dh/d[x; u] and the Hessian as zeros of their sizes,
  /// stamped with tag(). Functions that keep buffers of their own derive from StageData,
  /// override this and stamp their data with tag() too.
  virtual std::unique_ptr<StageData> createData() const;
  virtual void calc(StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& u) const = 0;
  /// Values and Jacobian.
  virtual void calcDiff(StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& u) const = 0;
  /// The Hessian of weights'h (weights of size nh). Self-contained: it evaluates whatever it needs
  /// at (x, u) and needs no earlier calc or calcDiff at that point; it may leave data.values and
  /// data.jacobian as they were (a caller that needs them at (x, u) calls calcDiff itself).
  virtual void calcHessian(StageData& data, const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& u,
                           const Eigen::Ref<const Eigen::VectorXd>& weights) const = 0;
  /// Stamped on the data this function makes, so that implementations can check that a data
  /// object is theirs before they cast it to their own type.
  const ModelTag& tag() const { return tag_; }

 private:
  ModelTag tag_;
};

}  // namespace atshift::ocp
