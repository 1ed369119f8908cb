// The reference baselines: zero velocity repeats the last context frame; interpolation lerps
// translations and slerps rotations (the reference's slerp) at k / (n + 1).
#include "mib/eval/baselines.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mib/core/rotation.h"
#include "mib/offline/error.h"

namespace mib::eval {
namespace {

Skeleton two_joints() {
  std::vector<Joint> joints(2);
  joints[0].name = "Hips";
  joints[1] = {"Spine", 0, Vec3(0, 10, 0), std::nullopt, {}};
  return Skeleton(joints);
}

struct Fixture {
  Skeleton skeleton = two_joints();
  std::vector<Pose> context;
  Pose target;

  Fixture() {
    Pose first = rest_pose(skeleton);
    Pose last = rest_pose(skeleton);
    last.translations[0] = Vec3(0, 90, 0);
    context = {first, last};
    target = rest_pose(skeleton);
    target.translations[0] = Vec3(30, 90, 0);
    target.rotations[1] = quat_from_axis_angle(1, degrees_to_radians(90.0));
  }

  InBetweenBatch batch(int n) const {
    InBetweenBatch batch;
    batch.skeleton = &skeleton;
    batch.requests.push_back({context, &target, n, {}});
    batch.requests.push_back({context, &target, 1, {}});
    return batch;
  }
};

TEST(ZeroVelocity, RepeatsTheLastContextFrame) {
  Fixture fixture;
  ZeroVelocityBaseline zerovel;
  std::vector<InBetweenAnswer> answers;
  zerovel.in_between(fixture.batch(4), &answers);
  ASSERT_EQ(answers.size(), 2u);
  ASSERT_EQ(answers[0].poses.size(), 4u);
  ASSERT_EQ(answers[1].poses.size(), 1u);
  for (const Pose& pose : answers[0].poses) {
    EXPECT_TRUE(pose.translations[0].isApprox(Vec3(0, 90, 0)));
    EXPECT_TRUE(pose.rotations[1].isApprox(Quat::Identity()));
  }
  // It arrives where it stands.
  EXPECT_TRUE(answers[0].arrival.translations[0].isApprox(Vec3(0, 90, 0)));
}

TEST(Interpolation, LerpsAndSlerpsAtEvenSteps) {
  Fixture fixture;
  InterpolationBaseline interp;
  std::vector<InBetweenAnswer> answers;
  interp.in_between(fixture.batch(2), &answers);
  // It arrives at the key, which it is built from.
  EXPECT_TRUE(answers[0].arrival.translations[0].isApprox(Vec3(30, 90, 0), 1e-12));
  std::vector<std::vector<Pose>> out;
  for (const InBetweenAnswer& answer : answers) out.push_back(answer.poses);
  ASSERT_EQ(out[0].size(), 2u);
  // Weights linspace(0, 1, 4)[1:-1] = 1/3, 2/3.
  EXPECT_TRUE(out[0][0].translations[0].isApprox(Vec3(10, 90, 0), 1e-12));
  EXPECT_TRUE(out[0][1].translations[0].isApprox(Vec3(20, 90, 0), 1e-12));
  EXPECT_NEAR(radians_to_degrees(quat_angle_between(out[0][0].rotations[1], Quat::Identity())),
              30.0, 1e-9);
  EXPECT_NEAR(radians_to_degrees(quat_angle_between(out[0][1].rotations[1], Quat::Identity())),
              60.0, 1e-9);
  // The single-frame request gets the midpoint.
  EXPECT_TRUE(out[1][0].translations[0].isApprox(Vec3(15, 90, 0), 1e-12));
  // Unmoving translations stay the offsets.
  EXPECT_TRUE(out[0][1].translations[1].isApprox(Vec3(0, 10, 0), 1e-12));
}

TEST(ReferenceSlerp, TakesTheShortPathAndMatchesSlerpForLargeAngles) {
  const Quat a = quat_from_axis_angle(2, 0.3);
  const Quat b = quat_from_axis_angle(1, 1.9);
  for (const double t : {0.0, 0.25, 0.5, 1.0}) {
    EXPECT_TRUE(reference_slerp(a, b, t).isApprox(a.slerp(t, b), 1e-12));
  }
  Quat flipped = b;
  flipped.coeffs() = -flipped.coeffs();
  EXPECT_TRUE(reference_slerp(a, flipped, 0.5).isApprox(a.slerp(0.5, b), 1e-12));
}

TEST(ReferenceSlerp, NearlyEqualRotationsBlendLinearly) {
  const Quat a = Quat::Identity();
  const Quat b = quat_from_axis_angle(0, 0.2);  // 1 - cos(0.1) < 0.01
  Quat expected;
  expected.coeffs() = 0.7 * a.coeffs() + 0.3 * b.coeffs();
  expected.normalize();
  EXPECT_TRUE(reference_slerp(a, b, 0.3).isApprox(expected, 1e-15));
  EXPECT_FALSE(reference_slerp(a, b, 0.3).isApprox(a.slerp(0.3, b), 1e-12));
}

TEST(MakeBaseline, KnownNamesOnly) {
  EXPECT_EQ(make_baseline("interp")->name(), "interp");
  EXPECT_EQ(make_baseline("zerovel")->display_name(), "zero-velocity");
  EXPECT_THROW(make_baseline("spline"), Error);
}

}  // namespace
}  // namespace mib::eval
