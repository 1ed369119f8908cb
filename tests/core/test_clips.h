// Small synthetic skeletons and clips for the core tests (no file I/O: the core has none).
#ifndef MIB_TESTS_CORE_TEST_CLIPS_H_
#define MIB_TESTS_CORE_TEST_CLIPS_H_

#include <cmath>
#include <random>

#include "mib/core/clip.h"
#include "mib/core/rotation.h"

namespace mib::test {

// A small symmetric biped: hips, spine, head, and two 3-bone legs and 2-bone arms, in centimetres,
// with its lateral axis along Z (as LaFAN1 rigs are built).
inline Skeleton make_biped() {
  std::vector<Joint> joints;
  auto add = [&](const char* name, int parent, Vec3 offset) {
    Joint j;
    j.name = name;
    j.parent = parent;
    j.offset = offset;
    joints.push_back(j);
    return static_cast<int>(joints.size()) - 1;
  };
  const int hips = add("Hips", -1, Vec3(0, 90, 0));
  const int spine = add("Spine", hips, Vec3(0, 10, 0));
  const int head = add("Head", spine, Vec3(2, 40, 0));
  joints[head].end_site = Vec3(0, 15, 0);
  for (const double side : {1.0, -1.0}) {
    const bool left = side > 0;
    const int up = add(left ? "LeftUpLeg" : "RightUpLeg", hips, Vec3(1, -2, side * 10));
    const int leg = add(left ? "LeftLeg" : "RightLeg", up, Vec3(0, -42, 0.5 * side));
    const int foot = add(left ? "LeftFoot" : "RightFoot", leg, Vec3(0, -40, 0));
    joints[foot].end_site = Vec3(12, -5, 0);
    const int arm = add(left ? "LeftArm" : "RightArm", spine, Vec3(0, 30, side * 18));
    const int hand = add(left ? "LeftHand" : "RightHand", arm, Vec3(0, -25, side * 4));
    joints[hand].end_site = Vec3(0, -8, 0);
  }
  for (Joint& j : joints) {
    j.channels = {Channel::kZrotation, Channel::kYrotation, Channel::kXrotation};
  }
  joints[0].channels.insert(joints[0].channels.begin(),
                            {Channel::kXposition, Channel::kYposition, Channel::kZposition});
  return Skeleton(std::move(joints));
}

inline Quat random_rotation(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Vec3 axis = Vec3(u(rng), u(rng), u(rng)).normalized();
  return Quat(Eigen::AngleAxisd(max_angle * u(rng), axis));
}

// A clip of `frames` smoothly varying random poses with a moving root.
inline Clip make_random_clip(const Skeleton& skeleton, int frames, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::vector<Quat> start(skeleton.num_joints());
  std::vector<Quat> end(skeleton.num_joints());
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    start[j] = random_rotation(rng, 1.2);
    end[j] = random_rotation(rng, 1.2);
  }
  Clip clip;
  clip.skeleton = skeleton;
  clip.frame_time = 1.0 / 30.0;
  for (int f = 0; f < frames; ++f) {
    const double t = frames > 1 ? static_cast<double>(f) / (frames - 1) : 0.0;
    Pose pose;
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      pose.rotations.push_back(start[j].slerp(t, end[j]));
      pose.translations.push_back(skeleton.joint(j).offset);
    }
    pose.translations[0] += Vec3(100.0 * t, 5.0 * std::sin(6.0 * t), -30.0 * t);
    clip.frames.push_back(pose);
  }
  return clip;
}

}  // namespace mib::test

#endif  // MIB_TESTS_CORE_TEST_CLIPS_H_
