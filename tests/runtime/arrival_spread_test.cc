// Spreading the arrival error over a segment: the body's correction grows in smoothly and ends on
// the key, planted feet keep their places until the feet are blended into the key's, feet in the
// air follow the body.
#include "mib/runtime/arrival_spread.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "runtime/foot_test_support.h"

namespace mib {
namespace {

GlobalPose turned(const LockFixture& f, GlobalPose pose, const char* joint, int axis,
                  double angle) {
  const size_t j = static_cast<size_t>(f.skeleton.find(joint));
  pose.rotations[j] = (pose.rotations[j] * quat_from_axis_angle(axis, angle)).normalized();
  f.assembler.update_descendants(static_cast<int>(j), &pose);
  return pose;
}

struct Segment {
  explicit Segment(const LockFixture& f, int steps) {
    setup.skeleton = &f.skeleton;
    setup.assembler = &f.assembler;
    // Walking forward 3 cm a frame; the network arrives with its left knee less bent than the
    // key's, 10 cm short and 5 cm to the side, turned 0.3 rad off the key's heading.
    for (int s = 1; s < steps; ++s) frames.push_back(bent_knees_pose(f, 0.03 * s));
    arrival = bent_knees_pose(f, 0.03 * steps);
    key = turned(f, bent_knees_pose(f, 0.03 * steps + 0.10), "LeftLeg", 2, 0.4);
    key.positions[0] += Vec3(0.05, 0.0, 0.0);
    key.rotations[0] = (quat_from_axis_angle(1, 0.3) * key.rotations[0]).normalized();
    f.assembler.update_descendants(0, &key);
    frames.push_back(key);
    contacts.assign(frames.size(), std::vector<float>());
  }
  ArrivalSpreadSetup setup;
  std::vector<GlobalPose> frames;
  GlobalPose arrival, key;
  std::vector<std::vector<float>> contacts;
};

TEST(ArrivalSpread, TheWeightEasesInAndOut) {
  EXPECT_EQ(spread_weight(0.0), 0.0);
  EXPECT_NEAR(spread_weight(0.5), 0.25, 1e-12);
  EXPECT_EQ(spread_weight(1.0), 1.0);
  double previous = 0.0;
  for (int i = 1; i <= 100; ++i) {
    const double w = spread_weight(i / 100.0);
    EXPECT_GT(w, previous);
    previous = w;
  }
  // No velocity at either end: the first and last steps are small.
  EXPECT_LT(spread_weight(0.01), 1e-6);
  EXPECT_GT(spread_weight(0.99), 1.0 - 1e-3);
}

TEST(ArrivalSpread, TheCorrectionGrowsInSmoothlyAndEndsOnTheKey) {
  const LockFixture f;
  constexpr int kSteps = 12;
  Segment segment(f, kSteps);
  const std::vector<GlobalPose> uncorrected = segment.frames;
  spread_arrival_error(segment.setup, segment.arrival, segment.key, segment.contacts,
                       segment.frames);
  const size_t knee = static_cast<size_t>(f.skeleton.find("LeftLeg"));
  const size_t thigh = static_cast<size_t>(f.skeleton.find("LeftUpLeg"));
  const Vec3 shift = segment.key.positions[0] - segment.arrival.positions[0];
  double previous_turn = 0.0;
  for (int s = 0; s + 1 < kSteps; ++s) {
    const GlobalPose& pose = segment.frames[static_cast<size_t>(s)];
    const GlobalPose& before = uncorrected[static_cast<size_t>(s)];
    const double weight = spread_weight((s + 1.0) / kSteps);
    // The root by `weight` of the key's difference, in position and heading.
    EXPECT_LT((pose.positions[0] - (before.positions[0] + weight * shift)).norm(), 1e-9) << s;
    const double turn = quat_angle_between(pose.rotations[0], before.rotations[0]);
    EXPECT_NEAR(turn, weight * 0.3, 1e-9) << s;
    EXPECT_GT(turn, previous_turn) << s;
    previous_turn = turn;
    // The knee in its thigh's frame, by `weight` of the 0.4 rad more it bends on the key.
    const Quat local = pose.rotations[thigh].conjugate() * pose.rotations[knee];
    const Quat local_before = before.rotations[thigh].conjugate() * before.rotations[knee];
    EXPECT_NEAR(quat_angle_between(local, local_before), weight * 0.4, 1e-9) << s;
    expect_bone_lengths(f.skeleton, pose, s);
  }
  // The key's frame is the key.
  for (size_t j = 0; j < segment.key.positions.size(); ++j) {
    EXPECT_EQ(segment.frames.back().positions[j], segment.key.positions[j]);
  }
  // Where the network arrived on the key there is nothing to correct.
  Segment exact(f, kSteps);
  const std::vector<GlobalPose> as_generated = exact.frames;
  spread_arrival_error(exact.setup, exact.arrival, exact.arrival, exact.contacts, exact.frames);
  for (int s = 0; s < kSteps; ++s) {
    for (int j = 0; j < f.skeleton.num_joints(); ++j) {
      const size_t i = static_cast<size_t>(j);
      EXPECT_LT((exact.frames[static_cast<size_t>(s)].positions[i] -
                 as_generated[static_cast<size_t>(s)].positions[i])
                    .norm(),
                1e-12);
    }
  }
}

TEST(ArrivalSpread, PlantedFeetKeepTheirPlaceUntilTheFeetAreBlendedIntoTheKey) {
  const LockFixture f;
  const FootLocker locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler);
  ASSERT_EQ(locker.num_feet(), 2);
  constexpr int kSteps = 30;  // at 30 fps the feet are blended over the last 9 frames
  Segment segment(f, kSteps);
  // Standing on the spot; the key 10 cm ahead (and turned, its knee bent, as above).
  for (int s = 0; s + 1 < kSteps; ++s)
    segment.frames[static_cast<size_t>(s)] = bent_knees_pose(f, 0.0);
  segment.arrival = bent_knees_pose(f, 0.0);
  segment.key = bent_knees_pose(f, 0.10);
  segment.frames.back() = segment.key;
  const std::vector<GlobalPose> uncorrected = segment.frames;
  const size_t planted = static_cast<size_t>(locker.foot_sensor(0));
  for (std::vector<float>& c : segment.contacts) {
    c.assign(f.sensors.size(), 0.0f);
    c[planted] = 1.0f;
  }
  segment.setup.feet = &locker;
  spread_arrival_error(segment.setup, segment.arrival, segment.key, segment.contacts,
                       segment.frames);
  const Vec3 planted_at = locker.sensor_position(uncorrected[0], 0);
  const Vec3 move =
      locker.sensor_position(segment.key, 1) - locker.sensor_position(uncorrected[0], 1);
  double free_share = 0.0;
  for (int s = 0; s + 1 < kSteps; ++s) {
    const GlobalPose& pose = segment.frames[static_cast<size_t>(s)];
    const double left = kSteps - (s + 1.0);
    // The body moves on with the correction.
    EXPECT_NEAR(pose.positions[0].z() - uncorrected[static_cast<size_t>(s)].positions[0].z(),
                0.10 * spread_weight((s + 1.0) / kSteps), 1e-9);
    // The planted foot waits until halfway through the feet's blend, then is moved on.
    const Vec3 at = locker.sensor_position(pose, 0);
    if (left >= 4.5) {
      EXPECT_LT((at - planted_at).norm(), 1e-9) << s;
    } else {
      EXPECT_NEAR((at - planted_at).z(), 0.10 * (1.0 - 2.0 * left / 9.0), 1e-9) << s;
    }
    // The foot in the air follows the body's correction a little behind it, and over the feet's
    // blend at least as the blend brings it on.
    const double share =
        (locker.sensor_position(pose, 1) - locker.sensor_position(uncorrected[0], 1)).dot(move) /
        move.squaredNorm();
    const double weight = spread_weight((s + 1.0) / kSteps);
    EXPECT_LE(share, std::max(weight, 1.0 - left / 9.0) + 1e-9) << s;
    EXPECT_GE(share, weight - 0.25) << s;
    if (left < 9.0) {
      EXPECT_GE(share, 1.0 - left / 9.0 - 1e-9) << s;
    }
    EXPECT_GE(share, free_share - 1e-9);
    free_share = share;
    expect_bone_lengths(f.skeleton, pose, s);
  }
}

}  // namespace
}  // namespace mib
