#pragma once
// A grid trajectory moved onto another number of intervals: a start for a finer or coarser
// transcription (a mesh study, a settle phase of other N), not an interpolation of the optimum.

#include "atshift/ocp/multiple_shooting.hpp"

namespace atshift::ocp {

/// `coarse` on `intervals` equal intervals: states linear between the coarse nodes, each new
/// interval taking the control of the coarse interval holding its midpoint; the same duration.
GridTrajectory resampleGrid(const GridTrajectory& coarse, int intervals);

}  // namespace atshift::ocp
