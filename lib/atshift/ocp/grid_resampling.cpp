#include "atshift/ocp/grid_resampling.hpp"

#include <algorithm>

namespace atshift::ocp {

GridTrajectory resampleGrid(const GridTrajectory& coarse, int intervals) {
  const int Nc = static_cast<int>(coarse.U.cols());
  GridTrajectory fine;
  fine.t_final = coarse.t_final;
  fine.X.resize(coarse.X.rows(), intervals + 1);
  fine.U.resize(coarse.U.rows(), intervals);
  for (int k = 0; k <= intervals; ++k) {
    const double s = static_cast<double>(k) * Nc / intervals;  // position on the coarse grid
    const int i = std::min(static_cast<int>(s), Nc - 1);
    const double a = s - i;
    fine.X.col(k) = (1.0 - a) * coarse.X.col(i) + a * coarse.X.col(i + 1);
  }
  for (int k = 0; k < intervals; ++k)
    fine.U.col(k) = coarse.U.col(std::min(static_cast<int>((k + 0.5) * Nc / intervals), Nc - 1));
  return fine;
}

}  // namespace atshift::ocp
