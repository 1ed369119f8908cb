#include "mib/runtime/foot_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mib/core/character_state.h"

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
      root_(skeleton.find(profile.root_bone)),
      biped_(profile.facing == FacingMethod::kHipsAndShoulders) {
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
    foot.chain = feature_bones(skeleton, joint);  // the foot and every joint below it
    foot.held_rotations.assign(foot.chain.size(), Quat::Identity());
    foot.toe_tip = skeleton.chain_end(joint);
    const auto& end_site = skeleton.joint(foot.toe_tip).end_site;
    if (end_site) foot.toe_tip_offset = *end_site;
    feet_.push_back(foot);
  }
}

Vec3 FootLocker::sensor_position(const GlobalPose& pose, int foot) const {
  const Foot& f = feet_[static_cast<size_t>(foot)];
  return contact_sensor_position(*skeleton_, pose, sensors_[static_cast<size_t>(f.sensor)]);
}

Vec3 FootLocker::toe_tip_position(const GlobalPose& pose, int foot) const {
  const Foot& f = feet_[static_cast<size_t>(foot)];
  const size_t tip = static_cast<size_t>(f.toe_tip);
  return pose.positions[tip] + pose.rotations[tip] * f.toe_tip_offset;
}

double FootLocker::lowest_toe_tip(const GlobalPose& pose) const {
  double lowest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_feet(); ++i) lowest = std::min(lowest, toe_tip_position(pose, i).y());
  return lowest;
}

void FootLocker::reset(const GlobalPose& pose) {
  for (int i = 0; i < num_feet(); ++i) {
    Foot& foot = feet_[static_cast<size_t>(i)];
    foot.target = sensor_position(pose, i);
    for (size_t k = 0; k < foot.chain.size(); ++k) {
      foot.held_rotations[k] = pose.rotations[static_cast<size_t>(foot.chain[k])];
    }
    foot.toe_target = toe_tip_position(pose, i);
    foot.toe_planted = foot.toe_target.y() < floor_height + toe_plant_height;
    foot.carry = Vec3::Zero();
    foot.fed = foot.target;
    foot.held = 0.0f;
  }
  hip_drop_ = 0.0;
}

double FootLocker::floor_lift(double depth) const {
  const double full = toe_floor_depth[0];
  const double none = std::max(toe_floor_depth[1], full);
  if (depth <= 0.0 || depth >= none) return 0.0;
  if (depth <= full) return depth;
  return full * (none - depth) / (none - full);
}

double FootLocker::at_rest(const Vec3& step) const {
  if (touchdown_speed[1] <= 0.0) return 1.0;
  const double speed = std::hypot(step.x(), step.z()) * frame_rate;
  if (speed <= touchdown_speed[0]) return 1.0;
  if (speed >= touchdown_speed[1]) return 0.0;
  return (touchdown_speed[1] - speed) / (touchdown_speed[1] - touchdown_speed[0]);
}

void FootLocker::hold_rotations(Foot* foot, double contact, GlobalPose* pose) const {
  for (size_t k = 0; k < foot->chain.size(); ++k) {
    Quat& predicted = pose->rotations[static_cast<size_t>(foot->chain[k])];
    foot->held_rotations[k] = foot->held_rotations[k].slerp(1.0 - contact, predicted).normalized();
    predicted = foot->held_rotations[k];
  }
  assembler_->update_descendants(foot->joint, pose);
}

void FootLocker::plant_toe(Foot* foot, double hold, double contact, GlobalPose* pose) const {
  const int index = static_cast<int>(foot - feet_.data());
  const Vec3 tip = toe_tip_position(*pose, index);
  const bool low = tip.y() < floor_height + toe_plant_height && hold > 0.0;
  if (!low) foot->toe_planted = false;
  Vec3 correction = Vec3::Zero();
  if (foot->toe_planted) {
    correction = foot->toe_target - tip;
    correction.y() = 0.0;
    // Held too far from the prediction: let go (the carried shift fades out below).
    Vec3 shift = sensor_position(*pose, index) + correction - foot->predicted;
    shift.y() = 0.0;
    if (shift.norm() > max_stretch * foot->leg_length) {
      foot->toe_planted = false;
      correction = Vec3::Zero();
    }
  } else if (low) {  // touches down where it is seen: no jump
    foot->toe_planted = true;
  }
  // A partial hold lets the place follow the prediction, as a contact below 1 lets a foot go.
  correction *= hold;
  if (foot->toe_planted) foot->toe_target = tip + correction;
  if (correction.squaredNorm() >= 1e-10) {
    solve(*foot, sensor_position(*pose, index) + correction, pose);
  }
  // What the foot is shifted by from the prediction is carried into the next frame, where the
  // ankle starts from it; once neither the toe nor a contact holds it, it fades out.
  const Vec3 shown = sensor_position(*pose, index);
  foot->target += (1.0 - contact) * (shown - foot->target);  // a lock starts where the foot is seen
  foot->carry = shown - foot->predicted;
  foot->carry.y() = 0.0;
  if (!foot->toe_planted) foot->carry *= toe_plant_fade + (1.0 - toe_plant_fade) * contact;
}

void FootLocker::apply(std::span<const float> contacts, GlobalPose* pose,
                       std::span<const float> hold) {
  // How far the body must come down for every locked leg to reach its target: for a hip at h and
  // a target t, the drop d with |t - (h - d y)| = the leg's reach.
  double needed = 0.0;
  double longest = 0.0;
  for (int i = 0; i < num_feet(); ++i) {
    Foot& foot = feet_[static_cast<size_t>(i)];
    const Vec3 predicted = sensor_position(*pose, i);
    foot.predicted = predicted;
    double c =
        std::clamp(static_cast<double>(contacts[static_cast<size_t>(foot.sensor)]), 0.0, 1.0);
    // A contact rises no further than the foot has come to rest; it may fall at once.
    c = std::min(c, std::max(static_cast<double>(foot.held), c * at_rest(predicted - foot.fed)));
    foot.held = static_cast<float>(c);
    // A free foot follows the prediction, shifted as far as a planted toe held it last frame.
    foot.target += (1.0 - c) * (predicted + foot.carry - foot.target);
    // A lock the body has moved too far from is dragged along at the limit: letting it go would
    // make the foot jump. Only a target further than twice the limit, which no drift reaches in
    // one frame (a jump of the whole body), is let go at once.
    const double limit = max_stretch * foot.leg_length;
    const Vec3 shift = foot.target - predicted;
    const double distance = shift.norm();
    const bool let_go = distance > 2.0 * limit;
    if (let_go) {
      foot.target = predicted;
      foot.carry = Vec3::Zero();
      foot.toe_planted = false;
    } else if (distance > limit) {
      foot.target = predicted + shift * (limit / distance);
    }
    const bool held = lock_rotation && biped_;
    if (held) hold_rotations(&foot, let_go ? 0.0 : c, pose);
    // An end-site sensor turns with the held rotation.
    const Vec3 now = held ? sensor_position(*pose, i) : predicted;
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
    Foot& foot = feet_[static_cast<size_t>(i)];
    // The solve moves the foot without turning it: its toe tip moves as the sensor does.
    const Vec3 sensor = sensor_position(*pose, i);
    const double tip_height = toe_tip_position(*pose, i).y() + (foot.target.y() - sensor.y());
    foot.target.y() += floor_lift(toe_floor - tip_height);
    if ((foot.target - sensor).squaredNorm() >= 1e-10) {
      solve(foot, foot.target, pose);
    }
    if (toe_plant_height > 0.0) {
      const size_t s = static_cast<size_t>(foot.sensor);
      const double h = std::clamp(hold.empty() ? 1.0 : static_cast<double>(hold[s]), 0.0, 1.0);
      plant_toe(&foot, h, foot.held, pose);
    }
    foot.fed = network_sees_result ? sensor_position(*pose, i) : foot.predicted;
  }
}

double foot_blend_progress(double progress, double contact, double t) {
  const double c = std::clamp(contact, 0.0, 1.0);
  progress += (1.0 - c) * (t - progress);
  return std::max(progress, std::max(0.0, 2.0 * t - 1.0));
}

void FootLocker::blend_foot(int foot, const GlobalPose& from, const GlobalPose& to, double weight,
                            GlobalPose* pose) const {
  shift_foot(foot, from, from, to, weight, weight, pose);
}

void FootLocker::shift_foot(int foot, const GlobalPose& base, const GlobalPose& from,
                            const GlobalPose& to, double weight, double across,
                            GlobalPose* pose) const {
  const Foot& f = feet_[static_cast<size_t>(foot)];
  const Vec3 move = sensor_position(to, foot) - sensor_position(from, foot);
  for (const int joint : f.chain) {
    const size_t j = static_cast<size_t>(joint);
    const Quat turn = (to.rotations[j] * from.rotations[j].conjugate()).normalized();
    pose->rotations[j] =
        (Quat::Identity().slerp(weight, turn).normalized() * base.rotations[j]).normalized();
  }
  assembler_->update_descendants(f.joint, pose);
  const Vec3 shift(across * move.x(), weight * move.y(), across * move.z());
  solve(f, sensor_position(base, foot) + shift, pose);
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
