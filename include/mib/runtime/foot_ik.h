// Foot locking from predicted contacts (reference-system.md section 7.2), with an analytic
// two-bone solver instead of the reference's iterative one: it reaches any reachable target
// exactly, keeps the knee in its current bending plane, and never flips the knee.
//
// Feet are the profile's contact sensors on legs (is_foot_joint): those below the profile's left or
// right hip for a biped, every one but the root bone for a quadruped (all four paws); hands are
// left alone. (Telling them by height in the rest pose fails for skeletons whose zero-rotation
// pose does not stand: Bandai Namco's bones all point along X there.) Each foot has a lock target
// that persists between frames:
//   target <- lerp(target, foot position, 1 - c)
// for contact value c in [0, 1], so a foot in contact stays where it touched down and a foot in
// the air follows the prediction. The two bones above the foot joint (thigh and shin) are turned
// so the sensor reaches the target; the foot keeps its world rotation. A target the predicted
// foot has moved further than `max_stretch` of the leg length from is dragged along at that
// distance, so a mistaken contact cannot twist the leg and the foot never jumps, as it would if
// the lock were let go (the network's own feet drift from the locks when it does not see the IK,
// ControllerOptions::foot_ik_feedback); only a target twice as far, which no drift reaches in one
// frame (the whole body jumped), is let go at once. When the body has moved on so far that a locked
// foot is out of reach of its leg (the network walks on while it still predicts contact, typically
// at toe-off), a leg cannot hold it alone and the foot would be dragged along: the whole body is
// lowered instead, by the least that lets every locked leg reach (at most `max_hip_drop` of the leg
// length), and rises back over a few frames once the legs reach again.
//
// A contact takes hold of a foot only once the network has brought that foot to rest
// (`touchdown_speed`: its step from the pose the network was fed, in m/s): the network's contacts
// often rise a few frames before its foot lands, and a lock set there stands 10-15 cm short of the
// landed foot, is pulled on by the network from the first frame and dragged along at the limit
// soon after (the in-contact sliding of the authoring example, tests/authoring). Once held, a foot
// stays held as long as its contact lasts, whatever the speed. `held_contact` is the contact a
// foot was held with: what the output reports as its contacts.
//
// A biped's foot in contact also keeps its world rotation, and that of the bones below it (the
// toes):
//   rotation <- slerp(rotation, predicted rotation, 1 - c)
// so a planted foot does not swivel or rock on the floor while the network's prediction of it
// wavers. Locking the ankle alone left the toes sliding as the foot turned about it. A
// quadruped's paws are not held: a paw rolls over its pad while it stands (on the MANN dog
// holding it raised foot skate by 8 % and L2P by 3 %, RESULTS.md section 0f).
//
// Toe planting: the toe tip (the end of the chain below the foot, its end site if it has one) is
// held where it touched the floor for as long as it stays within `toe_plant_height` of
// `floor_height`, whatever the predicted contact says: it is what rests on the floor through a
// heel-off, when the ankle already lifts and its contact has ended. The leg is solved so that the
// tip keeps its horizontal place (the foot's rotation is the prediction's); height is left to the
// prediction. The shift from the prediction that holding the tip took is carried into the next
// frame, where the ankle starts from it, so that the foot never jumps when its contact comes or
// goes. A tip that would have to be held further than `max_stretch` of the leg length from the
// prediction is let go, and a shift nothing holds any more fades out (`toe_plant_fade` per frame)
// instead of snapping back.
//
// Floor: a toe tip the network brings below `toe_floor` is lifted onto it (the foot's lock target
// rises with it, the foot keeping its rotation), so that feet do not sink into the ground: the
// LaFAN1 network's toe tips are 0.62 cm below the floor on average over 120-frame transitions, the
// ground truth's 0.08 (RESULTS.md section 0k). Only as far as a tip has sunk: one far below the
// floor is stepping down to a lower one (`toe_floor_depth`). A free leg the body was lowered for
// (max_hip_drop) may not reach back up onto the floor in full.
#ifndef MIB_RUNTIME_FOOT_IK_H_
#define MIB_RUNTIME_FOOT_IK_H_

#include <limits>
#include <span>
#include <vector>

#include "mib/core/contacts.h"
#include "mib/core/kinematics.h"
#include "mib/core/profile.h"
#include "mib/core/skeleton.h"
#include "mib/runtime/pose_assembly.h"

namespace mib {

// Whether contact bone `joint` of `profile` is a foot: below the left or right hip of a biped
// (hips-and-shoulders facing), any joint but the root bone of a quadruped (neck-hips facing).
bool is_foot_joint(const Skeleton& skeleton, const SkeletonProfile& profile, int joint);

class FootLocker {
 public:
  FootLocker() = default;
  // `sensors` are `profile`'s contact sensors on `skeleton` (contacts.h), in contact-feature order.
  FootLocker(const Skeleton& skeleton, const SkeletonProfile& profile,
             const std::vector<ContactSensor>& sensors, const PoseAssembler* assembler);

  int num_feet() const { return static_cast<int>(feet_.size()); }
  // The contact-feature index of each foot.
  int foot_sensor(int foot) const { return feet_[static_cast<size_t>(foot)].sensor; }

  // Lock targets at the feet of `pose` (a fresh start or a jump); toe tips near the floor are
  // planted where they are (set floor_height first).
  void reset(const GlobalPose& pose);
  // Updates the targets from `contacts` (one per sensor, in [0, 1]) and solves the legs of
  // `pose`. `hold` (one per sensor, in [0, 1]; empty: all 1) scales the toe planting of each
  // foot: below 1 a planted toe follows the prediction as a foot with contact `hold` would, so
  // that the feet can be let go toward a keyframe. Allocates nothing.
  void apply(std::span<const float> contacts, GlobalPose* pose, std::span<const float> hold = {});

  // The contact `foot` was held with in the last apply() (touchdown_speed).
  float held_contact(int foot) const { return feet_[static_cast<size_t>(foot)].held; }

  // Moves `foot` of `pose` (its world rotation and those below it, and the leg to its place) to
  // `weight` of the way from where it is on `from` to where it is on `to`.
  void blend_foot(int foot, const GlobalPose& from, const GlobalPose& to, double weight,
                  GlobalPose* pose) const;
  // Moves `foot` of `pose` to where it is on `base`, shifted by `weight` of its move from `from`
  // to `to` (its world rotations and those below it turned by that part of their turn, the leg
  // solved to the place), horizontally by `across` of it instead. blend_foot is shift_foot with
  // `base` = `from` and `across` = `weight`.
  void shift_foot(int foot, const GlobalPose& base, const GlobalPose& from, const GlobalPose& to,
                  double weight, double across, GlobalPose* pose) const;

  // Solves the leg of `foot` so that its sensor reaches `sensor_target` (as far as the leg
  // reaches), the foot keeping its world rotation.
  void move_sensor(int foot, const Vec3& sensor_target, GlobalPose* pose) const {
    solve(feet_[static_cast<size_t>(foot)], sensor_target, pose);
  }
  // The length of the leg of `foot` (thigh and shin).
  double leg_length(int foot) const { return feet_[static_cast<size_t>(foot)].leg_length; }
  // Where the sensor of `foot` is on `pose`.
  Vec3 sensor_position(const GlobalPose& pose, int foot) const;
  // Where `foot`'s sensor is held (its lock target, of the last apply()).
  Vec3 lock_target(int foot) const { return feet_[static_cast<size_t>(foot)].target; }
  // Where the toe tip of `foot` is on `pose`.
  Vec3 toe_tip_position(const GlobalPose& pose, int foot) const;
  // The height of the lowest toe tip of `pose` (infinity without feet).
  double lowest_toe_tip(const GlobalPose& pose) const;

  double max_stretch = 0.35;       // of the leg length
  double max_hip_drop = 0.1;       // of the leg length (0: never lower the body)
  bool lock_rotation = true;       // a biped's planted feet keep their rotation
  double floor_height = 0.0;       // metres (the controller sets it from the context)
  double toe_plant_height = 0.02;  // metres above the floor (0: no toe planting)
  double toe_plant_fade = 0.5;     // per frame, of a released tip's correction
  // Toe tips are kept at or above this height (metres; -infinity: anywhere), as far as they
  // have sunk: a tip up to `toe_floor_depth[0]` below it is lifted onto it; one
  // `toe_floor_depth[1]` or more below it steps down to a lower floor and is left where it is;
  // between, the lift fades out (the tip still goes down as the network moves it down).
  double toe_floor = -std::numeric_limits<double>::infinity();
  double toe_floor_depth[2] = {0.04, 0.12};
  // A contact takes hold of a foot in full while the network moves it (horizontally, from where
  // it was fed) no faster than `touchdown_speed[0]`, not at all from `touchdown_speed[1]` on
  // (m/s; {0, 0}: at any speed). Contact labels allow up to the profile's velocity threshold.
  double touchdown_speed[2] = {0.0, 0.0};
  double frame_rate = 30.0;         // frames per second, for touchdown_speed
  bool network_sees_result = true;  // the network is fed the solved pose (else the prediction)
  double hip_drop() const { return hip_drop_; }  // metres, of the last apply()

 private:
  struct Foot {
    int sensor = -1;  // index into the contact features
    int joint = -1;   // the foot joint
    int knee = -1;    // its parent
    int hip = -1;     // the knee's parent
    Vec3 target = Vec3::Zero();
    double leg_length = 0.0;
    // The foot joint and every joint below it, and the world rotations they are held at.
    std::vector<int> chain;
    std::vector<Quat> held_rotations;
    int toe_tip = -1;  // the joint at the end of the chain
    Vec3 toe_tip_offset = Vec3::Zero();
    bool toe_planted = false;
    Vec3 toe_target = Vec3::Zero();  // where a planted tip is held
    Vec3 carry = Vec3::Zero();       // horizontal shift from the prediction, into the next frame
    Vec3 predicted = Vec3::Zero();   // the sensor as predicted, this frame
    Vec3 fed = Vec3::Zero();         // the sensor on the pose the network was last fed
    float held = 0.0f;               // the contact it is held with (touchdown_speed)
  };
  // How far a contact may take hold of a foot the network moved by `step` in a frame.
  double at_rest(const Vec3& step) const;
  // How far a toe tip `depth` metres below toe_floor is lifted.
  double floor_lift(double depth) const;
  void hold_rotations(Foot* foot, double contact, GlobalPose* pose) const;
  void plant_toe(Foot* foot, double hold, double contact, GlobalPose* pose) const;
  void solve(const Foot& foot, const Vec3& sensor_target, GlobalPose* pose) const;

  const Skeleton* skeleton_ = nullptr;
  const PoseAssembler* assembler_ = nullptr;
  std::vector<ContactSensor> sensors_;
  std::vector<Foot> feet_;
  int root_ = -1;      // the profile's root bone: lowering it lowers the body
  bool biped_ = true;  // hips-and-shoulders facing: feet whose rotation can be held
  double hip_drop_ = 0.0;
};

// How far a foot being blended into a keyframe has come, from `progress` (its share so far) as
// the blend's weight reaches `t` in [0, 1], the foot's contact `contact` this frame: a foot in
// contact keeps its place and one in the air catches up; from halfway a still-planted foot is
// moved on (at least 2t - 1), so that it arrives with the blend.
double foot_blend_progress(double progress, double contact, double t);

// Two-bone inverse kinematics: turns `hip` and `knee` (world rotations, in place) so that the
// joint below the knee moves from `foot` to `target` (clamped to the reachable range); returns
// the new foot position. `bend_axis_hint` is used when the leg is straight.
Vec3 solve_two_bone(const Vec3& hip_position, const Vec3& knee_position, const Vec3& foot,
                    const Vec3& target, const Vec3& bend_axis_hint, Quat* hip, Quat* knee);

}  // namespace mib

#endif  // MIB_RUNTIME_FOOT_IK_H_
