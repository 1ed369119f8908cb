// The Catmull-Rom root path.
#include "mib/runtime/root_path.h"

#include <gtest/gtest.h>

namespace mib {
namespace {

TEST(CatmullRomPath, PassesThroughItsPointsAndHoldsAtTheEnds) {
  const CatmullRomPath path({{0.0, Vec3(0, 0, 0), {}},
                             {1.0, Vec3(1, 0, 0), {}},
                             {2.5, Vec3(1, 0, 2), {}},
                             {3.0, Vec3(0, 5, 2), {}}});
  EXPECT_LT((path.position(1.0) - Vec3(1, 0, 0)).norm(), 1e-12);
  EXPECT_LT((path.position(2.5) - Vec3(1, 0, 2)).norm(), 1e-12);
  EXPECT_LT((path.position(3.0) - Vec3(0, 0, 2)).norm(), 1e-12);  // y is ignored
  EXPECT_LT((path.position(-1.0) - Vec3(0, 0, 0)).norm(), 1e-12);
  EXPECT_LT((path.position(9.0) - Vec3(0, 0, 2)).norm(), 1e-12);
  EXPECT_LT(path.velocity(9.0).norm(), 1e-12);
  // Heading along +X at the start, +Z in the middle of the second segment.
  EXPECT_GT(path.direction(0.1).x(), 0.9);
  EXPECT_GT(path.direction(1.75).z(), 0.5);
  // After the end it keeps the last direction of travel (-X).
  EXPECT_LT(path.direction(5.0).x(), -0.9);
  EXPECT_NEAR(path.direction(5.0).norm(), 1.0, 1e-12);
}

TEST(CatmullRomPath, GivenFacingsWinOverTheTangent) {
  const double half_pi = 1.5707963267948966;
  const CatmullRomPath path({{0.0, Vec3(0, 0, 0), 0.0}, {1.0, Vec3(1, 0, 0), half_pi}});
  EXPECT_LT((path.direction(0.0) - Vec3(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((path.direction(1.0) - Vec3(1, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(path.direction(0.5).x(), std::sqrt(0.5), 1e-12);
}

}  // namespace
}  // namespace mib
