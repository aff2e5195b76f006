// The DMControl tolerance function against the closed forms of spec/surf.md §9.1.
#include "surf/tasks/tolerance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace surf {
namespace {

TEST(Tolerance, OneInsideBounds) {
  EXPECT_EQ(tolerance(1.3, 1.2, INFINITY, 0.6), 1.0);
  EXPECT_EQ(tolerance(1.2, 1.2, INFINITY, 0.6), 1.0);
  EXPECT_EQ(tolerance(0.0, -1.0, 1.0), 1.0);
}

TEST(Tolerance, HardIndicatorWithoutMargin) {
  EXPECT_EQ(tolerance(1.1999, 1.2, INFINITY, 0.0), 0.0);
  EXPECT_EQ(tolerance(2.0, -1.0, 1.0, 0.0, ToleranceSigmoid::kLinear), 0.0);
}

TEST(Tolerance, GaussianIsPowerOfValueAtMargin) {
  // walker "standing": 0.1^(((1.2 - z) / 0.6)^2) for z < 1.2
  for (double z : {1.1, 0.9, 0.6, 0.3, 0.0}) {
    const double d = (1.2 - z) / 0.6;
    EXPECT_NEAR(tolerance(z, 1.2, INFINITY, 0.6), std::pow(0.1, d * d), 1e-12) << z;
  }
  EXPECT_NEAR(tolerance(0.6, 1.2, INFINITY, 0.6), 0.1, 1e-12);  // exactly value_at_margin one margin away
}

TEST(Tolerance, LinearMatchesClippedForms) {
  // walker "move" (move_speed 1): clip(v, 0, 1); cheetah: clip(v / 10, 0, 1); quadruped move: clip(0.5 + v, 0, 1)
  for (double v : {-1.0, -0.2, 0.0, 0.25, 0.7, 1.0, 1.5}) {
    EXPECT_NEAR(tolerance(v, 1.0, INFINITY, 0.5, ToleranceSigmoid::kLinear, 0.5), std::clamp(v, 0.0, 1.0), 1e-12);
    EXPECT_NEAR(tolerance(v * 10, 10.0, INFINITY, 10.0, ToleranceSigmoid::kLinear, 0.0), std::clamp(v, 0.0, 1.0),
                1e-12);
    EXPECT_NEAR(tolerance(v, 0.5, INFINITY, 0.5, ToleranceSigmoid::kLinear, 0.5), std::clamp(0.5 + v, 0.0, 1.0),
                1e-12);
  }
  // upright = (1 + cos) / 2 for cos in [-1, 1]
  for (double c : {-1.0, -0.5, 0.0, 0.5, 1.0})
    EXPECT_NEAR(tolerance(c, 1.0, INFINITY, 2.0, ToleranceSigmoid::kLinear, 0.0), (1 + c) / 2, 1e-12);
}

TEST(Tolerance, RejectsBadArguments) {
  EXPECT_THROW(tolerance(0.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(tolerance(0.0, 1.0, 2.0, -1.0), std::invalid_argument);
  EXPECT_THROW(tolerance(0.0, 1.0, 2.0, 1.0, ToleranceSigmoid::kGaussian, 1.5), std::invalid_argument);
  EXPECT_EQ(tolerance(std::numeric_limits<double>::quiet_NaN(), 0.0, 1.0, 1.0), 0.0);
}

}  // namespace
}  // namespace surf
