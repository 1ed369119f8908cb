// Shared by the feature tests: a profile for the test biped, a straight walker and sequence
// building.
#ifndef MIB_TESTS_CORE_FEATURE_TEST_SUPPORT_H_
#define MIB_TESTS_CORE_FEATURE_TEST_SUPPORT_H_

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/test_clips.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/phase_series.h"
#include "mib/core/profile.h"
#include "mib/core/rotation.h"

namespace mib::test {

// The test biped (make_biped) with its feet and hands as contact sensors.
inline SkeletonProfile biped_feature_profile(double fps = 30.0) {
  SkeletonProfile profile;
  profile.name = "test-biped";
  profile.root_bone = "Hips";
  profile.left_hip = "LeftUpLeg";
  profile.right_hip = "RightUpLeg";
  profile.left_shoulder = "LeftArm";
  profile.right_shoulder = "RightArm";
  for (const char* bone : {"LeftHand", "RightHand", "LeftFoot", "RightFoot"}) {
    ContactBone contact;
    contact.bone = bone;
    profile.contacts.push_back(contact);
  }
  profile.unit_scale = 0.01;
  profile.frame_rate = fps;
  return profile;
}

// The biped standing still in its rest pose while gliding along +Z (its facing: the rest pose
// faces -X, the hips turn it by 90 degrees) at `speed` m/s.
inline Clip make_straight_walker(int frames, double fps, double speed = 1.0) {
  const Skeleton skeleton = make_biped();
  Clip clip;
  clip.skeleton = skeleton;
  clip.frame_time = 1.0 / fps;
  for (int f = 0; f < frames; ++f) {
    Pose pose = rest_pose(skeleton);
    pose.rotations[0] = quat_from_yaw(kPi / 2);
    pose.translations[0] = Vec3(0.0, 90.0, 100.0 * speed * f / fps);
    clip.frames.push_back(pose);
  }
  return clip;
}

inline MotionSequence build_sequence(const Clip& clip, const SkeletonProfile& profile,
                                     bool mirrored = false) {
  MotionSequence sequence;
  MotionSequenceOptions options;
  options.mirrored = mirrored;
  std::string error;
  EXPECT_TRUE(build_motion_sequence(clip, profile, options, &sequence, &error)) << error;
  return sequence;
}

// Smooth synthetic phases: channel c runs at 1 + c/2 Hz with amplitude 0.5 + 0.1 c.
inline PhaseSeries make_phases(int frames, int channels, double fps) {
  PhaseSeries series;
  series.fps = fps;
  series.resize(frames, channels);
  for (int f = 0; f < frames; ++f) {
    for (int c = 0; c < channels; ++c) {
      const double frequency = 1.0 + 0.5 * c;
      series.phase(f, c) = wrap_phase(frequency * f / fps + 0.1 * c);
      series.frequency(f, c) = static_cast<float>(frequency);
      series.amplitude(f, c) = static_cast<float>(0.5 + 0.1 * c + 0.05 * std::sin(0.1 * f));
    }
  }
  return series;
}

}  // namespace mib::test

#endif  // MIB_TESTS_CORE_FEATURE_TEST_SUPPORT_H_
