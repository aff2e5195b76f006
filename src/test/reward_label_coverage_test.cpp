// reward/label_coverage.h: the mean distance from the policy's latest states to the nearest labelled state, in
// the recent states' std units, against values worked out by hand; constant dimensions left out; empty sets.
#include <gtest/gtest.h>

#include <cmath>

#include "surf/reward/label_coverage.h"

namespace surf::reward {
namespace {

using nn::Matrix;

TEST(LabelCoverage, DistancesInStdUnitsToTheNearestLabelledState) {
  // Recent states (0, 5, 0) and (2, 5, 4): population std 1 and 2 on the varying dims, dim 1 constant.
  Matrix recent(2, 3);
  recent << 0, 5, 0,  //
      2, 5, 4;
  // Labelled: the first recent state exactly, and one 3 std away from the second on dim 0 only.
  Matrix labelled(2, 3);
  labelled << 0, 5, 0,  //
      5, 7, 4;  // dim 1 differs too, but it is constant in the recent states: left out
  // Row 0: 0. Row 1: nearest is (5, ., 4): (3 std, 0) -> sqrt(9 / 2); the other, (0, ., 0): (2, 2 std) -> 2.
  EXPECT_NEAR(mean_nearest_distance(recent, labelled), 0.5 * std::min(std::sqrt(4.5), 2.0), 1e-6);
  EXPECT_NEAR(mean_nearest_distance(recent, recent), 0.0, 1e-6) << "every recent state labelled";
  // Farther labels, larger distance.
  Matrix far = labelled;
  far.col(0).array() += 10;
  EXPECT_GT(mean_nearest_distance(recent, far), mean_nearest_distance(recent, labelled));
}

TEST(LabelCoverage, EmptyOrConstantIsNan) {
  Matrix recent(2, 2), constant(2, 2), none(0, 2);
  recent << 0, 1, 1, 2;
  constant << 3, 3, 3, 3;
  EXPECT_TRUE(std::isnan(mean_nearest_distance(recent, none)));
  EXPECT_TRUE(std::isnan(mean_nearest_distance(none, recent)));
  EXPECT_TRUE(std::isnan(mean_nearest_distance(constant, recent)));
  EXPECT_THROW(mean_nearest_distance(recent, Matrix(1, 3)), std::invalid_argument);
}

}  // namespace
}  // namespace surf::reward
