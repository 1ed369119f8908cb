#include "mib/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mib/core/rotation.h"

namespace mib::eval {
namespace {

bool descends_from(const Skeleton& skeleton, int joint, int ancestor) {
  if (ancestor < 0) return false;
  for (int j = skeleton.joint(joint).parent; j >= 0; j = skeleton.joint(j).parent) {
    if (j == ancestor) return true;
  }
  return false;
}

}  // namespace

double MeanAccumulator::mean() const {
  return weight > 0.0 ? sum / weight : std::numeric_limits<double>::quiet_NaN();
}

void accumulate_l2q(const GlobalMotion& truth, const GlobalMotion& predicted,
                    MeanAccumulator* out) {
  for (int f = 0; f < truth.num_frames; ++f) {
    double sum = 0.0;
    for (int j = 0; j < truth.num_joints; ++j) {
      sum += (predicted.rotation(f, j).coeffs() - truth.rotation(f, j).coeffs()).squaredNorm();
    }
    out->add(std::sqrt(sum));
  }
}

void accumulate_l2p(const GlobalMotion& truth, const GlobalMotion& predicted,
                    const PositionStats& stats, MeanAccumulator* out) {
  for (int f = 0; f < truth.num_frames; ++f) {
    double sum = 0.0;
    for (int j = 0; j < truth.num_joints; ++j) {
      // The means cancel in the difference; only the spread scales it.
      const Vec3 d = (predicted.position(f, j) - truth.position(f, j))
                         .cwiseQuotient(stats.std[static_cast<size_t>(j)]);
      sum += d.squaredNorm();
    }
    out->add(std::sqrt(sum));
  }
}

std::vector<FootPoint> foot_points(const SkeletonProfile& profile, const Skeleton& skeleton) {
  std::vector<FootPoint> feet;
  const bool quadruped = profile.facing == FacingMethod::kNeckHips;
  const int left_hip = skeleton.find(profile.left_hip);
  const int right_hip = skeleton.find(profile.right_hip);
  for (const ContactBone& contact : profile.contacts) {
    const int joint = skeleton.find(contact.bone);
    if (joint < 0) continue;
    if (!quadruped && !descends_from(skeleton, joint, left_hip) &&
        !descends_from(skeleton, joint, right_hip)) {
      continue;
    }
    // The tip of the foot's chain (the toe, or its end site) is the last part to leave the
    // ground; an ankle rises and moves forward during roll-off while still within 1.5 cm of its
    // standing height, which would count as skating.
    const int tip = skeleton.chain_end(joint);
    FootPoint foot;
    foot.joint = tip;
    const auto& end_site = skeleton.joint(tip).end_site;
    if (end_site) foot.local_offset = *end_site;
    feet.push_back(foot);
  }
  return feet;
}

void accumulate_foot_skate(const GlobalMotion& motion, const FootSkateOptions& options,
                           MeanAccumulator* out) {
  const double max_height = options.height_threshold_m / options.unit_scale;
  const double max_dy = options.vertical_speed_threshold * options.frame_time / options.unit_scale;
  const double to_cm = options.unit_scale * 100.0;
  for (const FootPoint& foot : options.feet) {
    // Vec3, not auto: an Eigen expression would refer to temporaries gone after the return.
    auto point = [&](int f) -> Vec3 {
      return motion.rotation(f, foot.joint) * foot.local_offset + motion.position(f, foot.joint);
    };
    Vec3 previous = point(0);
    for (int f = 1; f < motion.num_frames; ++f) {
      const Vec3 current = point(f);
      const Vec3 step = current - previous;
      if (current.y() - foot.ground_height < max_height && std::abs(step.y()) < max_dy) {
        out->add(std::hypot(step.x(), step.z()) * to_cm);
      }
      previous = current;
    }
  }
}

void accumulate_foot_penetration(const GlobalMotion& motion, const FootSkateOptions& options,
                                 MeanAccumulator* out) {
  const double to_cm = options.unit_scale * 100.0;
  for (const FootPoint& foot : options.feet) {
    for (int f = 1; f < motion.num_frames; ++f) {
      const Vec3 point =
          motion.rotation(f, foot.joint) * foot.local_offset + motion.position(f, foot.joint);
      out->add(std::max(0.0, foot.ground_height - point.y()) * to_cm);
    }
  }
}

void accumulate_joint_updates(std::span<const Pose> poses, double frame_time,
                              MeanAccumulator* out) {
  for (size_t f = 1; f < poses.size(); ++f) {
    const Pose& a = poses[f - 1];
    const Pose& b = poses[f];
    for (size_t j = 0; j < a.rotations.size(); ++j) {
      out->add(radians_to_degrees(quat_angle_between(a.rotations[j], b.rotations[j])) / frame_time);
    }
  }
}

void accumulate_target_reach(const GlobalMotion& motion, int frame, const GlobalMotion& target,
                             int target_frame, double unit_scale, MeanAccumulator* position_cm,
                             MeanAccumulator* rotation_deg) {
  for (int j = 0; j < motion.num_joints; ++j) {
    position_cm->add((motion.position(frame, j) - target.position(target_frame, j)).norm() *
                     unit_scale * 100.0);
    rotation_deg->add(radians_to_degrees(
        quat_angle_between(motion.rotation(frame, j), target.rotation(target_frame, j))));
  }
}

}  // namespace mib::eval
