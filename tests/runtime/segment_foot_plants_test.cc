// Planting the feet over a segment: a foot's run of frames on the floor is held at one place, the
// shift that takes is made up in the air, the segment's first and last frames are kept.
#include "mib/runtime/segment_foot_plants.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "mib/core/easing.h"
#include "runtime/foot_test_support.h"

namespace mib {
namespace {

constexpr int kSteps = 12;

// The biped walking forward 2 cm a frame on bent knees, its left foot lifted (the knee bent
// further) on the frames in `lifted`, its right foot on those in `right_lifted`; frame 0 is the
// segment's start.
struct Walk {
  explicit Walk(const LockFixture& f, std::vector<int> lifted, std::vector<int> right_lifted = {})
      : locker(f.skeleton, test::biped_feature_profile(), f.sensors, &f.assembler) {
    for (int s = 0; s < locker.num_feet(); ++s) {
      if (f.skeleton.joint(f.sensors[static_cast<size_t>(locker.foot_sensor(s))].joint).name ==
          "LeftFoot") {
        left = s;
      }
    }
    for (int k = 0; k <= kSteps; ++k) {
      GlobalPose pose = bent_knees_pose(f, 0.02 * k);
      for (const auto& [lifted_frames, leg] :
           {std::pair(&lifted, "LeftLeg"), {&right_lifted, "RightLeg"}}) {
        if (std::find(lifted_frames->begin(), lifted_frames->end(), k) == lifted_frames->end())
          continue;
        const size_t knee = static_cast<size_t>(f.skeleton.find(leg));
        pose.rotations[knee] = (pose.rotations[knee] * quat_from_axis_angle(2, 0.6)).normalized();
        f.assembler.update_descendants(static_cast<int>(knee), &pose);
      }
      (k == 0 ? start : frames.emplace_back()) = pose;
    }
    contacts.assign(frames.size(), std::vector<float>());
    setup.feet = &locker;
    setup.floor = locker.toe_tip_position(start, left).y();
  }
  Vec3 tip(int k, int foot) const {
    return locker.toe_tip_position(k == 0 ? start : frames[static_cast<size_t>(k - 1)], foot);
  }
  FootLocker locker;
  int left = -1;
  GlobalPose start;
  std::vector<GlobalPose> frames;            // frames 1 to kSteps
  std::vector<std::vector<float>> contacts;  // held contacts of each (none)
  SegmentFootPlantsSetup setup;
};

TEST(SegmentFootPlants, AFootOnTheFloorIsHeldAtOnePlaceAndMovedInTheAir) {
  const LockFixture f;
  Walk walk(f, {1, 2, 3, 10, 11});
  ASSERT_GE(walk.left, 0);
  walk.setup.step_distance = 1.0;  // the right foot's slide is not made a step (see below)
  const Walk before = walk;
  ASSERT_GT(before.tip(2, walk.left).y(), walk.setup.floor + 0.05);  // lifted is in the air
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  // Frames 4-9 on the floor: held at their mean place, 6.5 frames on.
  Vec3 mean = Vec3::Zero();
  for (int k = 4; k <= 9; ++k) mean += before.tip(k, walk.left);
  mean /= 6.0;
  for (int k = 4; k <= 9; ++k) {
    const Vec3 at = walk.tip(k, walk.left);
    EXPECT_NEAR(at.x(), mean.x(), 1e-9) << k;
    EXPECT_NEAR(at.z(), mean.z(), 1e-9) << k;
  }
  // In the air the shift blends from nothing on the start frame to the plant's (+5 cm on frame
  // 4), and from the plant's (-5 cm on frame 9) to nothing on the last frame.
  const double into = mean.z() - before.tip(4, walk.left).z();
  const double out_of = mean.z() - before.tip(9, walk.left).z();
  EXPECT_NEAR(into, 0.05, 1e-9);
  EXPECT_NEAR(out_of, -0.05, 1e-9);
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NEAR(walk.tip(k, walk.left).z() - before.tip(k, walk.left).z(),
                into * smoothstep(k / 4.0), 1e-9)
        << k;
  }
  for (int k = 10; k <= 11; ++k) {
    EXPECT_NEAR(walk.tip(k, walk.left).z() - before.tip(k, walk.left).z(),
                out_of * (1.0 - smoothstep((k - 9) / 3.0)), 1e-9)
        << k;
  }
  for (int k = 1; k <= kSteps; ++k) {
    const GlobalPose& pose = walk.frames[static_cast<size_t>(k - 1)];
    const GlobalPose& was = before.frames[static_cast<size_t>(k - 1)];
    // Heights, the foot's rotation and the body are kept; only the leg turns.
    EXPECT_NEAR(walk.tip(k, walk.left).y(), before.tip(k, walk.left).y(), 1e-9) << k;
    const size_t foot = static_cast<size_t>(f.skeleton.find("LeftFoot"));
    EXPECT_LT(quat_angle_between(pose.rotations[foot], was.rotations[foot]), 1e-9) << k;
    EXPECT_EQ(pose.positions[0], was.positions[0]);
    expect_bone_lengths(f.skeleton, pose, k);
  }
  // The last frame (the key) is kept as it is.
  for (size_t j = 0; j < walk.frames.back().positions.size(); ++j) {
    EXPECT_EQ(walk.frames.back().positions[j], before.frames.back().positions[j]);
  }
  // The right foot is on the floor from the first frame to the last: it can only move between
  // them evenly, as it already does.
  const int right = 1 - walk.left;
  for (int k = 1; k <= kSteps; ++k) {
    EXPECT_LT((walk.tip(k, right) - before.tip(k, right)).norm(), 1e-9) << k;
  }
}

TEST(SegmentFootPlants, ARunOnTheLastFrameIsHeldWhereTheLastFrameHasTheFoot) {
  const LockFixture f;
  Walk walk(f, {1, 2, 3, 4, 5, 6});
  const Walk before = walk;
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  const Vec3 end = before.tip(kSteps, walk.left);
  for (int k = 7; k <= kSteps; ++k) {
    EXPECT_NEAR(walk.tip(k, walk.left).z(), end.z(), 1e-9) << k;
  }
  // Frame 7 is held 10 cm on from where the foot was; frames 1-6 take that up smoothly.
  double previous = 0.0;
  for (int k = 1; k <= 6; ++k) {
    const double shift = walk.tip(k, walk.left).z() - before.tip(k, walk.left).z();
    EXPECT_NEAR(shift, 0.10 * smoothstep(k / 7.0), 1e-9) << k;
    EXPECT_GT(shift, previous) << k;
    previous = shift;
  }
}

TEST(SegmentFootPlants, AFootLeftTooFarBehindIsDraggedAtTheLimit) {
  const LockFixture f;
  Walk walk(f, {1, 2, 3, 10, 11});
  walk.setup.max_shift = 0.04 / walk.locker.leg_length(walk.left);  // the plant needs 5 cm
  // (Frames 4-9 leave no room for a 0.3 s step with a frame on the floor either side.)
  const Walk before = walk;
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  // Shifts of +5, +3, +1, -1, -3, -5 cm on frames 4-9 would hold it: the ends take 4 cm.
  const double wanted[] = {0.05, 0.03, 0.01, -0.01, -0.03, -0.05};
  for (int k = 4; k <= 9; ++k) {
    const double want = std::clamp(wanted[k - 4], -0.04, 0.04);
    EXPECT_NEAR(walk.tip(k, walk.left).z() - before.tip(k, walk.left).z(), want, 1e-9) << k;
  }
}

TEST(SegmentFootPlants, AFootHeldInContactIsOnTheFloorWhereverItsToeIs) {
  const LockFixture f;
  // The left toe is up on frames 6-7 as well (a heel on the floor, or a floor lower than the
  // one the plants are told of), but the foot is held there with contact 1.
  Walk walk(f, {1, 2, 3, 6, 7, 10, 11});
  Walk in_air = walk;
  in_air.setup.feet = &in_air.locker;
  const size_t sensor = static_cast<size_t>(walk.locker.foot_sensor(walk.left));
  for (int k = 6; k <= 7; ++k) {
    std::vector<float>& c = walk.contacts[static_cast<size_t>(k - 1)];
    c.assign(f.sensors.size(), 0.0f);
    c[sensor] = 1.0f;
  }
  const Walk before = walk;
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  plant_feet_over_segment(in_air.setup, in_air.start, in_air.contacts, in_air.frames);
  // One plant over frames 4-9, at their mean place.
  Vec3 mean = Vec3::Zero();
  for (int k = 4; k <= 9; ++k) mean += before.tip(k, walk.left);
  mean /= 6.0;
  for (int k = 4; k <= 9; ++k) {
    EXPECT_NEAR(walk.tip(k, walk.left).x(), mean.x(), 1e-9) << k;
    EXPECT_NEAR(walk.tip(k, walk.left).z(), mean.z(), 1e-9) << k;
  }
  // Not held, frames 6-7 are in the air between two plants, 4-5 and 8-9.
  EXPECT_GT(std::abs(in_air.tip(8, walk.left).z() - in_air.tip(5, walk.left).z()), 0.05);
  EXPECT_NEAR(in_air.tip(4, walk.left).z(), in_air.tip(5, walk.left).z(), 1e-9);
  EXPECT_NEAR(in_air.tip(8, walk.left).z(), in_air.tip(9, walk.left).z(), 1e-9);
}

TEST(SegmentFootPlants, AFootSlidFromTheStartToTheEndStepsThereInstead) {
  const LockFixture f;
  Walk walk(f, {});  // both feet slide 24 cm along the floor with the body
  const Walk before = walk;
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  // The first foot stands where the start has it, steps over 0.3 s (9 frames) centred where the
  // network's foot passed halfway (frame 6), and stands where the end has it.
  const int stepping = 0;
  const Vec3 from = before.tip(0, stepping);
  const Vec3 to = before.tip(kSteps, stepping);
  const int first = 2;
  const int last = 10;
  double previous = 0.0;
  double highest = 0.0;
  for (int k = 1; k < kSteps; ++k) {
    const Vec3 at = walk.tip(k, stepping);
    const double lift = at.y() - before.tip(k, stepping).y();
    if (k < first || k > last) {
      const Vec3& place = k < first ? from : to;
      EXPECT_NEAR(at.x(), place.x(), 1e-9) << k;
      EXPECT_NEAR(at.z(), place.z(), 1e-9) << k;
      EXPECT_NEAR(lift, 0.0, 1e-9) << k;
      continue;
    }
    EXPECT_GT(lift, 0.005) << k;
    EXPECT_GT(at.z() - from.z(), previous) << k;
    previous = at.z() - from.z();
    highest = std::max(highest, lift);
  }
  EXPECT_LT(previous, to.z() - from.z());
  EXPECT_NEAR(highest, walk.setup.step_lift * (to.z() - from.z()), 1e-6);
  for (int k = 1; k <= kSteps; ++k) {
    expect_bone_lengths(f.skeleton, walk.frames[static_cast<size_t>(k - 1)], k);
  }
  // The other foot has no 0.3 s left while the first stands: it keeps sliding rather than leave
  // the body with no foot on the floor.
  for (int k = 1; k <= kSteps; ++k) {
    EXPECT_LT((walk.tip(k, 1) - before.tip(k, 1)).norm(), 1e-9) << k;
  }
}

TEST(SegmentFootPlants, AFootTheBodyOutrunsStepsInsteadOfBeingDragged) {
  const LockFixture f;
  // The left foot is on the floor on frames 1-11, where the body carries it 20 cm; held at its
  // mean place it would stand 10 cm off at the run's ends, beyond a limit of 4. (The right foot
  // is lifted halfway, so that it has no room to step itself.)
  Walk walk(f, {0, kSteps}, {6});
  walk.setup.floor = walk.tip(1, walk.left).y();  // the start, lifted, is not on it
  walk.setup.max_shift = 0.04 / walk.locker.leg_length(walk.left);
  Walk dragged = walk;
  dragged.setup.feet = &dragged.locker;
  dragged.setup.step_distance = 1.0;  // no steps
  const Walk before = walk;
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  plant_feet_over_segment(dragged.setup, dragged.start, dragged.contacts, dragged.frames);
  // Without the step the run's ends are dragged at the limit; with it, frames 1 and 11 are
  // plants of their own, where the network has the foot, and frames 2-10 (0.3 s) step from the
  // one to the other in the air.
  EXPECT_NEAR(dragged.tip(1, walk.left).z() - before.tip(1, walk.left).z(), 0.04, 1e-9);
  for (const int k : {1, 11}) {
    EXPECT_LT((walk.tip(k, walk.left) - before.tip(k, walk.left)).norm(), 1e-9) << k;
  }
  double previous = before.tip(1, walk.left).z();
  for (int k = 2; k <= 10; ++k) {
    EXPECT_GT(walk.tip(k, walk.left).y(), before.tip(k, walk.left).y() + 0.005) << k;
    EXPECT_GT(walk.tip(k, walk.left).z(), previous) << k;
    previous = walk.tip(k, walk.left).z();
  }
}

TEST(SegmentFootPlants, ASlideShorterThanAStepIsLeftOnTheFloor) {
  const LockFixture f;
  Walk walk(f, {});
  walk.setup.step_distance = 0.25;  // more than the 24 cm the feet slide
  const Walk before = walk;
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  for (int foot = 0; foot < 2; ++foot) {
    for (int k = 1; k <= kSteps; ++k) {
      EXPECT_LT((walk.tip(k, foot) - before.tip(k, foot)).norm(), 1e-9) << foot << " " << k;
    }
  }
}

TEST(SegmentFootPlants, ATwoFrameSegmentIsLeftAsItIs) {
  const LockFixture f;
  Walk walk(f, {});
  walk.frames.resize(1);
  const Walk before = walk;
  plant_feet_over_segment(walk.setup, walk.start, walk.contacts, walk.frames);
  EXPECT_EQ(walk.frames[0].positions, before.frames[0].positions);
}

}  // namespace
}  // namespace mib
