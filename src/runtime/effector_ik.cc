#include "mib/runtime/effector_ik.h"

#include <algorithm>
#include <cmath>

#include "mib/runtime/foot_ik.h"

namespace mib {
namespace {

bool is_below(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = skeleton.joint(joint).parent; j >= 0; j = skeleton.joint(j).parent) {
    if (j == ancestor) return true;
  }
  return false;
}

// The range of distances from the top of a limb that solve_two_bone reaches exactly (it keeps
// the limb a little away from straight and from folded flat).
double max_reach(double upper, double lower) { return (upper + lower) * 0.999; }

// A limb bent by less than about 2 degrees counts as straight; it is seeded with a bend of twice
// 3 degrees.
constexpr double kNearlyStraight = 0.035;
constexpr double kSeedBend = 0.05;

Vec3 safe_direction(const Vec3& v) {
  const double n = v.norm();
  return n > 1e-12 ? Vec3(v / n) : Vec3::UnitY();
}
double min_reach(double upper, double lower) { return std::abs(upper - lower) * 1.001 + 1e-6; }

}  // namespace

std::vector<int> end_effector_joints(const Skeleton& skeleton, const SkeletonProfile& profile) {
  std::vector<int> joints;
  const int root = skeleton.find(profile.root_bone);
  if (root < 0) return joints;
  for (const ContactBone& contact : profile.contacts) {
    const int joint = skeleton.find(contact.bone);
    if (joint < 0 || joint == root) continue;
    const int mid = skeleton.joint(joint).parent;
    const int top = mid >= 0 ? skeleton.joint(mid).parent : -1;
    if (top < 0 || top == root || !is_below(skeleton, top, root)) continue;
    if (std::find(joints.begin(), joints.end(), joint) == joints.end()) joints.push_back(joint);
  }
  return joints;
}

EffectorSolver::EffectorSolver(const Skeleton& skeleton, const SkeletonProfile& profile,
                               const PoseAssembler* assembler)
    : skeleton_(&skeleton), assembler_(assembler), joints_(end_effector_joints(skeleton, profile)) {
  for (int joint : joints_) {
    Limb limb;
    limb.joint = joint;
    limb.mid = skeleton.joint(joint).parent;
    limb.top = skeleton.joint(limb.mid).parent;
    limb.upper = skeleton.joint(limb.mid).offset.norm();
    limb.lower = skeleton.joint(joint).offset.norm();
    limb.leg = is_foot_joint(skeleton, profile, joint);
    limbs_.push_back(limb);
  }
}

int EffectorSolver::limb_of(int joint) const {
  for (size_t i = 0; i < limbs_.size(); ++i) {
    if (limbs_[i].joint == joint) return static_cast<int>(i);
  }
  return -1;
}

int EffectorSolver::limb_top(int joint) const {
  const int limb = limb_of(joint);
  return limb >= 0 ? limbs_[static_cast<size_t>(limb)].top : -1;
}

std::string EffectorSolver::names() const {
  std::string list;
  for (int joint : joints_) list += (list.empty() ? "" : ", ") + skeleton_->joint(joint).name;
  return list.empty() ? std::string("none") : list;
}

bool EffectorSolver::check(std::span<const EffectorTarget> targets, std::string* error) const {
  for (size_t i = 0; i < targets.size(); ++i) {
    const EffectorTarget& t = targets[i];
    if (t.joint < 0 || t.joint >= skeleton_->num_joints() || !is_effector(t.joint)) {
      *error = "joint " + std::to_string(t.joint) +
               (t.joint >= 0 && t.joint < skeleton_->num_joints()
                    ? " (" + skeleton_->joint(t.joint).name + ")"
                    : std::string()) +
               " is not an end effector of the model (its end effectors: " + names() + ")";
      return false;
    }
    const std::string& name = skeleton_->joint(t.joint).name;
    if (!t.position.allFinite() || (t.match_rotation && !t.rotation.coeffs().allFinite())) {
      *error = "the target of effector " + name + " is not finite";
      return false;
    }
    if (t.match_rotation && std::abs(t.rotation.norm() - 1.0) > 1e-3) {
      *error = "the target rotation of effector " + name + " is not a unit quaternion";
      return false;
    }
    for (size_t k = 0; k < i; ++k) {
      const EffectorTarget& other = targets[k];
      if (other.joint == t.joint) {
        *error = "effector " + name + " is given twice";
        return false;
      }
      for (const auto& [mover, moved] : {std::pair(&t, &other), std::pair(&other, &t)}) {
        const int top = limb_top(mover->joint);
        if (is_below(*skeleton_, moved->joint, top)) {
          *error = "effectors " + skeleton_->joint(other.joint).name + " and " + name +
                   " cannot both be constrained: turning the limb of " +
                   skeleton_->joint(mover->joint).name + " (from " + skeleton_->joint(top).name +
                   ") moves " + skeleton_->joint(moved->joint).name;
          return false;
        }
      }
    }
  }
  return true;
}

double EffectorSolver::shortfall(const EffectorTarget& target, const GlobalPose& pose,
                                 Vec3* direction) const {
  const int index = limb_of(target.joint);
  if (index < 0) return 0.0;
  const Limb& limb = limbs_[static_cast<size_t>(index)];
  const Vec3 d = target.position - pose.positions[static_cast<size_t>(limb.top)];
  const double distance = d.norm();
  const double far = distance - max_reach(limb.upper, limb.lower);
  const double near = min_reach(limb.upper, limb.lower) - distance;
  if (direction) {
    const Vec3 toward = distance > 1e-12 ? Vec3(d / distance) : Vec3::Zero();
    *direction = far >= near ? toward : Vec3(-toward);
  }
  return std::max({far, near, 0.0});
}

void EffectorSolver::solve(const EffectorTarget& target, double weight, const Vec3& forward,
                           GlobalPose* pose) const {
  const int index = limb_of(target.joint);
  if (index < 0) return;
  const Limb& limb = limbs_[static_cast<size_t>(index)];
  const size_t top = static_cast<size_t>(limb.top);
  const size_t mid = static_cast<size_t>(limb.mid);
  const size_t joint = static_cast<size_t>(limb.joint);
  const double w = std::clamp(weight, 0.0, 1.0);
  const Vec3 now = pose->positions[joint];
  const Vec3 goal = now + w * (target.position - now);
  const Quat old_rotation = pose->rotations[joint];
  const Quat new_rotation = target.match_rotation
                                ? Quat(old_rotation.slerp(w, target.rotation).normalized())
                                : old_rotation;
  // solve_two_bone bends a limb in the plane it already bends in, which a (nearly) straight limb
  // does not define well: a mocap leg a degree off straight may bend sideways. Such a limb that
  // has to bend is first bent a little the natural way: a knee toward the facing, an elbow away
  // from it (or, for a limb along the facing, a knee up and an elbow down).
  const Vec3 a = pose->positions[top];
  const Vec3 ab = safe_direction(pose->positions[mid] - a);
  const Vec3 bc = safe_direction(now - pose->positions[mid]);
  if (ab.cross(bc).norm() < kNearlyStraight && (goal - a).norm() < (now - a).norm()) {
    Vec3 side = limb.leg ? forward : Vec3(-forward);
    side -= ab * ab.dot(side);
    if (side.norm() < 0.1) side = (limb.leg ? 1.0 : -1.0) * (Vec3::UnitY() - ab * ab.y());
    const Vec3 axis = ab.cross(side);
    if (axis.norm() > 1e-9) {
      const Vec3 k = axis.normalized();
      pose->rotations[top] =
          (Quat(Eigen::AngleAxisd(kSeedBend, k)) * pose->rotations[top]).normalized();
      pose->rotations[mid] =
          (Quat(Eigen::AngleAxisd(-kSeedBend, k)) * pose->rotations[mid]).normalized();
      pose->rotations[joint] = old_rotation;
      assembler_->update_descendants(limb.top, pose);
    }
  }
  const Vec3 upper = pose->positions[mid] - a;
  const Vec3 hint = limb.leg ? upper.cross(forward) : forward.cross(upper);
  solve_two_bone(a, pose->positions[mid], pose->positions[joint], goal, hint, &pose->rotations[top],
                 &pose->rotations[mid]);
  // The joint keeps its world rotation (or takes the target's), and what hangs from it (toes,
  // fingers) turns with it.
  pose->rotations[joint] = new_rotation;
  if (target.match_rotation) {
    const Quat turn = (new_rotation * old_rotation.conjugate()).normalized();
    for (int j = limb.joint + 1; j < skeleton_->num_joints(); ++j) {
      if (is_below(*skeleton_, j, limb.joint)) {
        pose->rotations[static_cast<size_t>(j)] =
            (turn * pose->rotations[static_cast<size_t>(j)]).normalized();
      }
    }
  }
  assembler_->update_descendants(limb.top, pose);
}

}  // namespace mib
