// The compromise of a trade-off front (trade_off_knee.hpp): the point farthest below the chord
// between the normalised ends, on fronts whose knee is known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "atshift/optimization/trade_off_knee.hpp"

namespace atshift {
namespace {

TEST(FrontKnee, IsThePointFarthestBelowTheNormalisedChord) {
  // Normalised: (0, 1), (0.1, 0.1), (0.5, 0.02), (1, 0): the second is 0.8/√2 below the chord, the
  // third 0.48/√2; the scales of T and A do not matter.
  EXPECT_EQ(frontKnee({2.0, 2.1, 2.5, 3.0}, {50.0, 5.0, 1.0, 0.0}), 1);
  EXPECT_EQ(frontKnee({2.0, 2.1, 2.5, 3.0}, {50.0, 45.0, 1.0, 0.0}), 2);
  // A straight front has every point on the chord: the first (min T) wins the tie.
  EXPECT_EQ(frontKnee({0.0, 1.0, 2.0}, {2.0, 1.0, 0.0}), 0);
  EXPECT_EQ(frontKnee({}, {}), 0);
  EXPECT_EQ(frontKnee({1.0}, {3.0}), 0);
  // Scaled by 1000 in T and 1e-6 in A: the same knee.
  EXPECT_EQ(frontKnee({2000.0, 2100.0, 2500.0, 3000.0}, {50e-6, 5e-6, 1e-6, 0.0}), 1);
}

}  // namespace
}  // namespace atshift
