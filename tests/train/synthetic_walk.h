// A synthetic periodic motion for the PAE tests: the small biped of the core tests walking on the
// spot and forward, every limb swinging at one frequency, so the answer the network must find is
// known exactly.
#ifndef MIB_TESTS_TRAIN_SYNTHETIC_WALK_H_
#define MIB_TESTS_TRAIN_SYNTHETIC_WALK_H_

#include <cmath>
#include <string>
#include <vector>

#include "core/test_clips.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/profile.h"
#include "mib/train/pae_input.h"

namespace mib::test {

// The biped's profile: centimetres, 30 Hz, lateral axis Z (so it mirrors across Z), feet contacts.
inline SkeletonProfile synthetic_biped_profile() {
  SkeletonProfile profile;
  profile.name = "synthetic-biped";
  profile.root_bone = "Hips";
  profile.left_hip = "LeftUpLeg";
  profile.right_hip = "RightUpLeg";
  profile.left_shoulder = "LeftArm";
  profile.right_shoulder = "RightArm";
  for (const char* bone : {"LeftFoot", "RightFoot"}) {
    ContactBone contact;
    contact.bone = bone;
    profile.contacts.push_back(contact);
  }
  profile.mirror_axis = 2;
  profile.unit_scale = 0.01;
  profile.frame_rate = 30.0;
  return profile;
}

// `seconds` of the biped moving along +X at 1 m/s while its knees, feet, hands, spine and head
// oscillate at `frequency` Hz, each along its own axis and with its own phase, and the hips bob.
// The oscillations are translations of the joints (rotations stay identity), and the joints that
// define the facing (upper legs, arms) keep their place relative to the hips, so the root frame
// moves without turning and every root-relative joint velocity is an exact sinusoid at
// `frequency`.
inline Clip make_synthetic_walk(double frequency, double seconds, double fps = 30.0) {
  const Skeleton skeleton = make_biped();
  Clip clip;
  clip.skeleton = skeleton;
  clip.frame_time = 1.0 / fps;
  const int frames = static_cast<int>(std::lround(seconds * fps));
  struct Oscillator {
    const char* joint;
    Vec3 amplitude;  // centimetres
    double phase;    // radians
  };
  const Oscillator oscillators[] = {
      {"Spine", Vec3(0, 2, 1), 0.0},      {"Head", Vec3(3, 0, 2), 0.5 * M_PI},
      {"LeftLeg", Vec3(12, 0, 0), 0.0},   {"RightLeg", Vec3(12, 0, 0), M_PI},
      {"LeftFoot", Vec3(15, 6, 0), 0.3},  {"RightFoot", Vec3(15, 6, 0), M_PI + 0.3},
      {"LeftHand", Vec3(10, 0, 0), M_PI}, {"RightHand", Vec3(10, 0, 0), 0.0},
  };
  for (int f = 0; f < frames; ++f) {
    const double t = f / fps;
    const double angle = 2.0 * M_PI * frequency * t;
    Pose pose;
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      pose.rotations.push_back(Quat::Identity());
      pose.translations.push_back(skeleton.joint(j).offset);
    }
    for (const Oscillator& o : oscillators) {
      pose.translations[skeleton.find(o.joint)] += o.amplitude * std::sin(angle + o.phase);
    }
    pose.translations[0] += Vec3(100.0 * t, 3.0 * std::sin(angle), 0.0);
    clip.frames.push_back(pose);
  }
  return clip;
}

// The PAE input of a clip (original and, with `mirrored`, the mirror), as read_pae_clips builds it.
inline std::vector<train::PaeClip> synthetic_pae_clips(const Clip& clip, bool mirrored,
                                                       double cutoff_hz = 3.25) {
  std::vector<train::PaeClip> clips;
  for (int copy = 0; copy < (mirrored ? 2 : 1); ++copy) {
    MotionSequenceOptions options;
    options.mirrored = copy == 1;
    MotionSequence sequence;
    std::string error;
    if (!build_motion_sequence(clip, synthetic_biped_profile(), options, &sequence, &error)) {
      ADD_FAILURE() << error;
      return clips;
    }
    train::PaeClip out;
    out.path = copy == 0 ? "synthetic.bvh" : "synthetic.bvh (mirror)";
    out.mirrored = options.mirrored;
    out.num_joints = sequence.clip.skeleton.num_joints();
    out.curves = train::pae_input_curves(sequence, cutoff_hz);
    clips.push_back(std::move(out));
  }
  return clips;
}

}  // namespace mib::test

#endif  // MIB_TESTS_TRAIN_SYNTHETIC_WALK_H_
