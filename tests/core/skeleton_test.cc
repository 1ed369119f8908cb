// Skeleton queries: the end of a chain of only children.
#include "mib/core/skeleton.h"

#include <gtest/gtest.h>

#include "core/test_clips.h"

namespace mib {
namespace {

TEST(Skeleton, ChainEndFollowsOnlyChildren) {
  const Skeleton skeleton = test::make_biped();
  const int left_foot = skeleton.find("LeftFoot");
  EXPECT_EQ(skeleton.chain_end(skeleton.find("LeftUpLeg")), left_foot);
  EXPECT_EQ(skeleton.chain_end(left_foot), left_foot);  // a leaf is its own end
  // The hips have several children: the chain stops there.
  EXPECT_EQ(skeleton.chain_end(skeleton.find("Hips")), skeleton.find("Hips"));
  EXPECT_EQ(skeleton.chain_end(skeleton.find("LeftArm")), skeleton.find("LeftHand"));
}

}  // namespace
}  // namespace mib
