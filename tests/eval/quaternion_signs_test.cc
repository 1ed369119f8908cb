// The signs of an in-between's quaternions: continuous from the context, into the key's
// hemisphere, the rotations untouched; a local flip accounts for the parent's.
#include "mib/eval/quaternion_signs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mib::eval {
namespace {

const std::vector<int> kParents = {-1, 0};  // a root and one child

Quat yaw(double degrees) {
  const double half = degrees * M_PI / 360.0;
  return Quat(std::cos(half), 0.0, std::sin(half), 0.0);  // the continuous track's sign
}

Quat roll(double degrees) {
  const double half = degrees * M_PI / 360.0;
  return Quat(std::cos(half), 0.0, 0.0, std::sin(half));
}

Pose pose_of(const Quat& root, const Quat& child) {
  Pose pose;
  pose.rotations = {root, child};
  pose.translations = {Vec3::Zero(), Vec3(0.0, 1.0, 0.0)};
  return pose;
}

Quat negated(const Quat& q) {
  Quat out = q;
  out.coeffs() = -q.coeffs();
  return out;
}

// The global rotation of the child (its parent's times its own).
Quat child_global(const Pose& pose) { return pose.rotations[0] * pose.rotations[1]; }

// The same rotation, whatever the sign.
void expect_same_rotation(const Quat& a, const Quat& b) {
  EXPECT_NEAR(std::abs(a.coeffs().dot(b.coeffs())), 1.0, 1e-12);
}

TEST(ChooseQuaternionSigns, MakesATurnOfMoreThanHalfACircleContinuousIntoTheKey) {
  // The root turns 200 degrees over the gap, the long way, as the motion did: its quaternions
  // are continuous from the context and arrive on the key's, though the key's quaternion and the
  // context's point into opposite hemispheres. Written with alternating signs, they are fixed.
  constexpr int kGap = 9;
  const Pose before = pose_of(yaw(0.0), roll(10.0));
  const Pose after = pose_of(yaw(200.0), roll(10.0));
  ASSERT_LT(before.rotations[0].coeffs().dot(after.rotations[0].coeffs()), 0.0);
  std::vector<Pose> gap, given;
  for (int k = 1; k <= kGap; ++k) {
    Quat root = yaw(200.0 * k / (kGap + 1));
    Quat child = roll(10.0);
    if (k % 2 == 0) root = negated(root);
    if (k % 3 == 0) child = negated(child);
    gap.push_back(pose_of(root, child));
  }
  given = gap;
  choose_quaternion_signs(kParents, before, gap, after);
  Quat previous_root = before.rotations[0];
  Quat previous_child = child_global(before);
  for (int k = 0; k < kGap; ++k) {
    SCOPED_TRACE(k);
    expect_same_rotation(gap[k].rotations[0], given[k].rotations[0]);
    expect_same_rotation(gap[k].rotations[1], given[k].rotations[1]);
    EXPECT_GT(gap[k].rotations[0].coeffs().dot(previous_root.coeffs()), 0.0);
    EXPECT_GT(child_global(gap[k]).coeffs().dot(previous_child.coeffs()), 0.0);
    previous_root = gap[k].rotations[0];
    previous_child = child_global(gap[k]);
  }
  EXPECT_GT(previous_root.coeffs().dot(after.rotations[0].coeffs()), 0.0);
  EXPECT_GT(previous_child.coeffs().dot(child_global(after).coeffs()), 0.0);
}

TEST(ChooseQuaternionSigns, WhereTheGapTurnsTheOtherWayItsEndsTakeTheSignsOfTheirEnds) {
  // The gap turns the root 160 degrees the short way to the key's rotation, whose quaternion (of
  // a 200 degree turn) lies in the other hemisphere: no sign choice is continuous at both ends,
  // so the frames near the context keep its hemisphere and those near the key take the key's.
  // The child, held still under the root, changes with it.
  constexpr int kGap = 9;
  const Pose before = pose_of(yaw(0.0), Quat::Identity());
  const Pose after = pose_of(yaw(200.0), Quat::Identity());
  std::vector<Pose> gap;
  for (int k = 1; k <= kGap; ++k)
    gap.push_back(pose_of(yaw(-160.0 * k / (kGap + 1)), Quat::Identity()));
  choose_quaternion_signs(kParents, before, gap, after);
  EXPECT_GT(gap.front().rotations[0].coeffs().dot(before.rotations[0].coeffs()), 0.9);
  EXPECT_GT(gap.back().rotations[0].coeffs().dot(after.rotations[0].coeffs()), 0.9);
  EXPECT_GT(child_global(gap.back()).coeffs().dot(child_global(after).coeffs()), 0.9);
  // The child's local rotation did not have to change: only the root's global sign did.
  EXPECT_GT(gap.back().rotations[1].w(), 0.0);
}

TEST(ChooseQuaternionSigns, FlipsALocalQuaternionByItsOwnSignOverItsParents) {
  // Frame 1 writes the root negated (its child's global quaternion flips with it, so the child's
  // local one must stay); frame 2 writes only the child negated (so only it flips).
  const Pose still = pose_of(Quat::Identity(), roll(30.0));
  std::vector<Pose> gap = {still, pose_of(negated(Quat::Identity()), roll(30.0)),
                           pose_of(Quat::Identity(), negated(roll(30.0)))};
  choose_quaternion_signs(kParents, still, gap, still);
  for (const Pose& pose : gap) {
    EXPECT_GT(pose.rotations[0].w(), 0.0);
    EXPECT_GT(pose.rotations[1].w(), 0.0);
  }
}

TEST(ChooseQuaternionSigns, AnEmptyGapIsLeftAlone) {
  std::vector<Pose> gap;
  choose_quaternion_signs(kParents, pose_of(yaw(0.0), yaw(0.0)), gap, pose_of(yaw(0.0), yaw(0.0)));
  EXPECT_TRUE(gap.empty());
}

}  // namespace
}  // namespace mib::eval
