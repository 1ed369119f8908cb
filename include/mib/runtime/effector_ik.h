// End-effector constraints of keyframes (the paper's "certain end effectors serve as constraints to
// be reached"): a hand or a foot that must be at a world position, and optionally at a world
// rotation, when a keyframe is reached.
//
// The end effectors of a model are its contact bones (profile.contacts) other than the root bone
// that end a limb of two bones below the root bone: the hands and feet of a biped, the paws of a
// dog. Each limb is the effector joint, its parent (knee, elbow) and grandparent (hip, shoulder);
// it is turned by the analytic two-bone solver of foot_ik.h (solve_two_bone), which keeps the limb
// in its current bending plane, so knees and elbows never flip. Two effectors of one key must not
// share a limb: turning one limb must not move the other effector (the test biped's one-bone arms
// both hang from the spine, so only one of its hands can be an effector at a time).
//
// Everything is in metres, world space, on the controller's skeleton (joint offsets in metres).
#ifndef MIB_RUNTIME_EFFECTOR_IK_H_
#define MIB_RUNTIME_EFFECTOR_IK_H_

#include <span>
#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"
#include "mib/runtime/pose_assembly.h"

namespace mib {

// One end-effector constraint: `joint` (one of end_effector_joints()) reaches `position` (world,
// metres); with `match_rotation` it also takes the world rotation `rotation`, else it keeps the
// rotation the motion gives it.
struct EffectorTarget {
  int joint = -1;
  Vec3 position = Vec3::Zero();
  bool match_rotation = false;
  Quat rotation = Quat::Identity();
};

// The end effectors of `profile` on `skeleton`, in contact order (any length unit).
std::vector<int> end_effector_joints(const Skeleton& skeleton, const SkeletonProfile& profile);

class EffectorSolver {
 public:
  EffectorSolver() = default;
  // `skeleton` (metres) and `assembler` (made for it) must outlive the solver.
  EffectorSolver(const Skeleton& skeleton, const SkeletonProfile& profile,
                 const PoseAssembler* assembler);

  const std::vector<int>& joints() const { return joints_; }
  bool is_effector(int joint) const { return limb_of(joint) >= 0; }
  // The effectors' names, "Hand_L, Hand_R, Foot_L, Foot_R", for messages.
  std::string names() const;
  // The joint a limb hangs from (the hip of a foot, the shoulder of a hand); -1 if not an effector.
  int limb_top(int joint) const;

  // False with *error (naming the joint) when a target is not an effector, is not finite, names a
  // joint a second time, or hangs from a limb that another target's limb moves.
  bool check(std::span<const EffectorTarget> targets, std::string* error) const;

  // Turns the limb of `target.joint` so that the joint moves the fraction `weight` (in [0, 1]) of
  // the way from where it is to the target: at 1 it is there (up to rounding) when the target is
  // within reach of the limb. With match_rotation the joint turns the same fraction toward the
  // target rotation. `forward` (the character's facing) picks the bending direction of a limb that
  // is exactly straight: knees forward, elbows back. Everything below the limb follows; nothing
  // else moves. Allocates nothing.
  void solve(const EffectorTarget& target, double weight, const Vec3& forward,
             GlobalPose* pose) const;

  // How far `target.position` lies outside the range the limb can reach from where its top joint
  // is in `pose` (0 when reachable), and the direction in which the top would have to move to
  // bring it within reach (toward a target too far, away from one too near).
  double shortfall(const EffectorTarget& target, const GlobalPose& pose,
                   Vec3* direction = nullptr) const;

 private:
  struct Limb {
    int joint = -1;
    int mid = -1;
    int top = -1;
    double upper = 0.0;  // top -> mid
    double lower = 0.0;  // mid -> joint
    bool leg = false;    // a foot's (is_foot_joint): bends like a knee
  };
  int limb_of(int joint) const;

  const Skeleton* skeleton_ = nullptr;
  const PoseAssembler* assembler_ = nullptr;
  std::vector<int> joints_;
  std::vector<Limb> limbs_;
};

}  // namespace mib

#endif  // MIB_RUNTIME_EFFECTOR_IK_H_
