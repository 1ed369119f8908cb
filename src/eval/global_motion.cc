#include "mib/eval/global_motion.h"

namespace mib::eval {

void global_motion(const ScoringKinematics& kinematics, std::span<const Pose> poses,
                   GlobalMotion* out) {
  const Skeleton& skeleton = *kinematics.skeleton;
  const int joints = skeleton.num_joints();
  out->num_frames = static_cast<int>(poses.size());
  out->num_joints = joints;
  const size_t size = poses.size() * static_cast<size_t>(joints);
  out->rotations.resize(size);
  out->positions.resize(size);
  const std::vector<Vec3>* fixed = kinematics.fixed_offsets ? &*kinematics.fixed_offsets : nullptr;
  for (size_t f = 0; f < poses.size(); ++f) {
    const Pose& pose = poses[f];
    Quat* rotations = &out->rotations[f * static_cast<size_t>(joints)];
    Vec3* positions = &out->positions[f * static_cast<size_t>(joints)];
    rotations[0] = pose.rotations[0];
    positions[0] = pose.translations[0];
    for (int j = 1; j < joints; ++j) {
      const size_t i = static_cast<size_t>(j);
      const size_t parent = static_cast<size_t>(skeleton.joint(j).parent);
      const Vec3& offset = fixed != nullptr ? (*fixed)[i] : pose.translations[i];
      positions[i] = rotations[parent] * offset + positions[parent];
      rotations[i] = rotations[parent] * pose.rotations[i];
    }
  }
}

GlobalMotion global_motion(const ScoringKinematics& kinematics, std::span<const Pose> poses) {
  GlobalMotion motion;
  global_motion(kinematics, poses, &motion);
  return motion;
}

}  // namespace mib::eval
