#pragma once
// Value-with-derivatives results of the powertrain component functions.
//
// Every component function returns its value together with its first and second
// derivatives in one call ("values and derivatives side by side, never out of sync"): the
// optimiser needs exact Hessians, the simulator only reads .value. The types are fixed-size,
// so returning them never touches the heap.

#include <Eigen/Core>

namespace atshift {

/// f(x), f'(x), f''(x) of a function of one variable.
struct Derivatives1D {
  double value = 0.0;
  double first = 0.0;   ///< df/dx
  double second = 0.0;  ///< d²f/dx²
};

/// f(x), grad f(x), Hessian of f(x) for a function of N variables (N small and fixed).
/// The order of the variables is stated by the function that returns it.
template <int N>
struct Derivatives {
  double value = 0.0;
  Eigen::Matrix<double, N, 1> gradient = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, N> hessian = Eigen::Matrix<double, N, N>::Zero();
};

/// What a table lookup does with a query outside the table: an error during simulation, a
/// constraint on the range during optimisation, never a silent extrapolation
/// (docs/formats.md §3.4).
enum class TableBounds {
  Check,   ///< throw std::domain_error naming the table, the query and the range (simulation)
  Extend,  ///< extend the end cubic (optimiser: the range is imposed as a bound elsewhere,
           ///< but line searches and finite differences may step just outside it)
};

}  // namespace atshift
