#include "mib/runtime/foot_ik.h"

#include <algorithm>
#include <cmath>

namespace mib {
namespace {

double clamped_acos(double x) { return std::acos(std::clamp(x, -1.0, 1.0)); }

Vec3 safe_normalized(const Vec3& v, const Vec3& fallback) {
  const double n = v.norm();
  return n > 1e-9 ? Vec3(v / n) : fallback;
}

}  // namespace

Vec3 solve_two_bone(const Vec3& hip_position, const Vec3& knee_position, const Vec3& foot,
                    const Vec3& target, const Vec3& bend_axis_hint, Quat* hip, Quat* knee) {
  const Vec3 a = hip_position;
  const Vec3 b = knee_position;
  const Vec3 c = foot;
  const double upper = (b - a).norm();
  const double lower = (c - b).norm();
  if (upper < 1e-9 || lower < 1e-9) return c;
  const double reach = std::clamp((target - a).norm(), std::abs(upper - lower) * 1.001 + 1e-6,
                                  (upper + lower) * 0.999);
  // Angles at the hip (between hip->foot and hip->knee) and at the knee, now and wanted.
  const Vec3 ac = safe_normalized(c - a, Vec3::UnitY());
  const Vec3 ab = safe_normalized(b - a, Vec3::UnitY());
  const Vec3 ba = -ab;
  const Vec3 bc = safe_normalized(c - b, Vec3::UnitY());
  const double hip_angle_now = clamped_acos(ac.dot(ab));
  const double knee_angle_now = clamped_acos(ba.dot(bc));
  const double hip_angle =
      clamped_acos((lower * lower - upper * upper - reach * reach) / (-2.0 * upper * reach));
  const double knee_angle =
      clamped_acos((reach * reach - upper * upper - lower * lower) / (-2.0 * upper * lower));
  Vec3 bend_axis = ac.cross(ab);
  bend_axis = bend_axis.norm() > 1e-6 ? Vec3(bend_axis.normalized())
                                      : safe_normalized(bend_axis_hint, Vec3::UnitX());
  const Quat bend_hip(Eigen::AngleAxisd(hip_angle - hip_angle_now, bend_axis));
  const Quat bend_knee(Eigen::AngleAxisd(knee_angle - knee_angle_now, bend_axis));
  // Then swing the whole leg so that hip->foot points at the target.
  const Vec3 at = safe_normalized(target - a, ac);
  const Vec3 swing_axis = ac.cross(at);
  Quat swing = Quat::Identity();
  if (swing_axis.norm() > 1e-9) {
    swing = Quat(Eigen::AngleAxisd(clamped_acos(ac.dot(at)), swing_axis.normalized()));
  }
  const Quat hip_turn = (swing * bend_hip).normalized();
  *hip = (hip_turn * *hip).normalized();
  *knee = (hip_turn * bend_knee * *knee).normalized();
  const Vec3 new_knee = a + hip_turn * (b - a);
  return new_knee + (hip_turn * bend_knee) * (c - b);
}

bool is_foot_joint(const Skeleton& skeleton, const SkeletonProfile& profile, int joint) {
  if (joint < 0 || joint >= skeleton.num_joints() || joint == skeleton.find(profile.root_bone)) {
    return false;
  }
  if (profile.facing == FacingMethod::kNeckHips) return true;
  for (const std::string* hip : {&profile.left_hip, &profile.right_hip}) {
    const int h = skeleton.find(*hip);
    if (h < 0) continue;
    for (int j = skeleton.joint(joint).parent; j >= 0; j = skeleton.joint(j).parent) {
      if (j == h) return true;
    }
  }
  return false;
}

FootLocker::FootLocker(const Skeleton& skeleton, const SkeletonProfile& profile,
                       const std::vector<ContactSensor>& sensors, const PoseAssembler* assembler)
    : skeleton_(&skeleton),
      assembler_(assembler),
      sensors_(sensors),
      root_(skeleton.find(profile.root_bone)) {
  for (size_t s = 0; s < sensors.size(); ++s) {
    const int joint = sensors[s].joint;
    if (!is_foot_joint(skeleton, profile, joint)) continue;
    const int knee = skeleton.joint(joint).parent;
    const int hip = knee >= 0 ? skeleton.joint(knee).parent : -1;
    if (knee < 0 || hip < 0) continue;
    Foot foot;
    foot.sensor = static_cast<int>(s);
    foot.joint = joint;
    foot.knee = knee;
    foot.hip = hip;
    foot.leg_length = skeleton.joint(knee).offset.norm() + skeleton.joint(joint).offset.norm();
    feet_.push_back(foot);
  }
}

Vec3 FootLocker::sensor_position(const GlobalPose& pose, int foot) const {
  const Foot& f = feet_[static_cast<size_t>(foot)];
  return contact_sensor_position(*skeleton_, pose, sensors_[static_cast<size_t>(f.sensor)]);
}

void FootLocker::reset(const GlobalPose& pose) {
  for (int i = 0; i < num_feet(); ++i)
    feet_[static_cast<size_t>(i)].target = sensor_position(pose, i);
  hip_drop_ = 0.0;
}

void FootLocker::apply(std::span<const float> contacts, GlobalPose* pose) {
  // How far the body must come down for every locked leg to reach its target: for a hip at h and
  // a target t, the drop d with |t - (h - d y)| = the leg's reach.
  double needed = 0.0;
  double longest = 0.0;
  for (int i = 0; i < num_feet(); ++i) {
    Foot& foot = feet_[static_cast<size_t>(i)];
    const Vec3 now = sensor_position(*pose, i);
    const double c =
        std::clamp(static_cast<double>(contacts[static_cast<size_t>(foot.sensor)]), 0.0, 1.0);
    foot.target = foot.target + (1.0 - c) * (now - foot.target);
    if ((foot.target - now).norm() > max_stretch * foot.leg_length) foot.target = now;
    longest = std::max(longest, foot.leg_length);
    if ((foot.target - now).squaredNorm() < 1e-10) continue;
    const Vec3 joint_target =
        foot.target - (now - pose->positions[static_cast<size_t>(foot.joint)]);
    const Vec3 v = joint_target - pose->positions[static_cast<size_t>(foot.hip)];
    const double reach = 0.998 * (skeleton_->joint(foot.knee).offset.norm() +
                                  skeleton_->joint(foot.joint).offset.norm());
    if (v.squaredNorm() <= reach * reach || v.y() >= 0.0) continue;
    const double across = v.x() * v.x() + v.z() * v.z();
    needed = std::max(needed,
                      across < reach * reach ? -v.y() - std::sqrt(reach * reach - across) : -v.y());
  }
  // Down at once (a dragged foot is worse than a sudden dip of a few millimetres), up gently.
  hip_drop_ = needed >= hip_drop_ ? needed : hip_drop_ + 0.25 * (needed - hip_drop_);
  hip_drop_ = std::min(hip_drop_, max_hip_drop * longest);
  if (hip_drop_ > 1e-6 && root_ >= 0) {
    pose->positions[static_cast<size_t>(root_)].y() -= hip_drop_;
    assembler_->update_descendants(root_, pose);
  }
  for (int i = 0; i < num_feet(); ++i) {
    const Foot& foot = feet_[static_cast<size_t>(i)];
    if ((foot.target - sensor_position(*pose, i)).squaredNorm() < 1e-10) continue;
    solve(foot, foot.target, pose);
  }
}

void FootLocker::solve(const Foot& foot, const Vec3& sensor_target, GlobalPose* pose) const {
  const size_t hip = static_cast<size_t>(foot.hip);
  const size_t knee = static_cast<size_t>(foot.knee);
  const size_t joint = static_cast<size_t>(foot.joint);
  const Quat foot_rotation = pose->rotations[joint];
  const Vec3 sensor =
      contact_sensor_position(*skeleton_, *pose, sensors_[static_cast<size_t>(foot.sensor)]);
  // The foot joint's target keeps the sensor's offset from it (the foot does not turn).
  const Vec3 joint_target = sensor_target - (sensor - pose->positions[joint]);
  // Bend hint: the knee bends about the axis across the leg and the character's heading.
  const Vec3 hint =
      (pose->positions[knee] - pose->positions[hip]).cross(pose->rotations[hip] * Vec3::UnitZ());
  solve_two_bone(pose->positions[hip], pose->positions[knee], pose->positions[joint], joint_target,
                 hint, &pose->rotations[hip], &pose->rotations[knee]);
  // World rotations below the knee are unchanged; only positions move with the leg.
  pose->rotations[joint] = foot_rotation;
  assembler_->update_descendants(foot.hip, pose);
}

}  // namespace mib
