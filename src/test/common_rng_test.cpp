// Seeded determinism of the project's random source.
#include "surf/common/rng.h"

#include <gtest/gtest.h>

namespace surf {
namespace {

TEST(Rng, SameSeedSameStream) {
  Rng a(12345), b(12345), c(12346);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.uniform(), y = b.uniform(), z = c.uniform();
    EXPECT_EQ(x, y);
    differs |= (x != z);
    EXPECT_GE(x, 0.0);
    EXPECT_LT(x, 1.0);
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, IntegerIsInclusiveAndCoversRange) {
  Rng r(1);
  int seen[11] = {0};
  for (int i = 0; i < 5000; ++i) {
    const auto v = r.integer(45, 55);
    ASSERT_GE(v, 45);
    ASSERT_LE(v, 55);
    ++seen[v - 45];
  }
  for (int k = 0; k < 11; ++k) EXPECT_GT(seen[k], 300) << "value " << 45 + k;
}

}  // namespace
}  // namespace surf
