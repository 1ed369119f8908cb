// The autoregressive in-betweening controller: steps a character frame by frame from its current
// state toward a keyframe that must be reached at a given frame (reference-system.md section 6,
// paper section 3).
//
// Each step encodes the state (the same encoders training used), runs the network once and
// blends its two predictions of the next frame: the ego-centric one (in the character's root
// frame) and the goal-centric one (in the target's frame), with weight w = (elapsed / duration)^2,
// so the character moves freely early in a transition and is pulled onto the target as time runs
// out. Phases advance by the predicted frequencies and are pulled toward the predicted phase
// vectors, so motion keeps cycling however long the transition. Predicted contacts feed back
// and lock the feet (foot_ik.h); bone lengths are restored (pose_assembly.h).
//
// At the keyframe's frame the reach error of the prediction is recorded, then the state is set
// to the keyframe exactly, so the next segment starts from it. The output pose blends into the
// keyframe over the last `blend_in` of a segment; the autoregressive state does not (as in the
// reference, the correction is for display only). With foot IK a planted foot waits to be blended
// until it lifts (blend_feet_in_air), so that it does not slide into the key's place.
//
// A segment's first prediction differs from the motion before it (the context, or the motion
// that arrived at the last key) by a one-step error the network makes; shown as is, it pops.
// The difference, with that motion carried on at its velocity, is faded out over
// `inertialization` seconds (inertialization, as game engines blend between animations), so
// the first frame continues the motion exactly and the network's own motion takes over.
//
// A model driven far off its training data can diverge (each output further out than the last,
// until they overflow). An output no character could take is replaced by the last sane one and
// counted (diverged_frames()), so a bad model gives a visibly stuck or sliding character and a
// warning, never non-finite poses.
//
// Partial keyframes (the paper's end-effector constraints, KeyPose::partial): only some of a key
// must be met (its root bone, hands or feet at given positions); the model fills in the rest.
// The network still needs a whole target pose: a partial key's `pose` is the reference the
// unconstrained joints are taken from (a clip frame, or, when empty, the character's own pose at
// set_target, moved onto the key's root: the motion it already has is the least surprising body
// for joints nobody asked for), with every effector solved into it by two-bone IK, so that the
// target the network is pulled toward agrees with the constraints. At the key the constraints
// are met exactly (effector_ik.h: the two-bone solver, no knee or elbow flips); the correction
// blends in over the last `effector_blend_in` of the segment (eased, so there is no pop) and
// becomes the state at the key. When the root bone is free and the body arrives a little off, it
// is moved (not turned) by the least that brings every effector within reach of its limb. Feet
// are let go toward a partial key only where it moves them (their effectors, or all when the
// root bone is pinned). Full keys may carry effectors too: they are solved into the key
// pose, which is met exactly as before. last_reach_error() reports how far the prediction was
// from the effectors before the correction and what remains after it.
//
// Everything is in metres and seconds at the model's frame rate, world space, Y up. Buffers are
// sized in the constructor and start(); step() allocates nothing.
#ifndef MIB_RUNTIME_CONTROLLER_H_
#define MIB_RUNTIME_CONTROLLER_H_

#include <functional>
#include <span>
#include <string>
#include <vector>

#include "mib/core/character_state.h"
#include "mib/core/contacts.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/output_decoder.h"
#include "mib/runtime/control_series.h"
#include "mib/runtime/effector_ik.h"
#include "mib/runtime/foot_ik.h"
#include "mib/runtime/model.h"
#include "mib/runtime/moe_network.h"
#include "mib/runtime/pose_assembly.h"

namespace mib {

// A pose to reach: every joint of the controller's skeleton in world space (metres), its
// character root and the posture bones' velocities (metres per second; empty means at rest).
//
// What must be met at the key:
//   - a full key (partial = false): every posture bone of `pose`, and then `effectors` (solved
//     into `pose` at set_target; their limbs must reach them from the pose);
//   - a partial key: only the root bone of `pose` (when pin_root_bone: its position and
//     rotation, the body carried along) and `effectors`. The rest of `pose` is the network's
//     target and otherwise free; `pose` may be empty (no joints): the controller's own pose at
//     set_target moved onto `root`. `root` is where the key is (the path leads there); it is not
//     pinned unless the root bone is.
struct KeyPose {
  GlobalPose pose;
  RootTransform root;
  std::vector<Vec3> velocities;
  bool partial = false;
  bool pin_root_bone = false;  // partial keys only
  std::vector<EffectorTarget> effectors;
};

// The keyframe at `frame` of `sequence`, with the sequence's (smoothed) root and the bones'
// velocities, exactly as training sees a target.
KeyPose key_pose_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                          int frame);

// A root path for trajectory control: ground position, facing direction (unit, horizontal) and
// velocity at a time in seconds (the controller's clock: 0 at start()).
struct PathPoint {
  Vec3 position = Vec3::Zero();
  Vec3 direction = Vec3::UnitZ();
  Vec3 velocity = Vec3::Zero();
};
using RootPath = std::function<PathPoint(double time)>;

// A toe plant height for ControllerOptions::toe_plant_height: the foot skate metric's 1.5 cm
// and a little more.
inline constexpr double kToePlantHeight = 0.02;

// Metres per second: faster than any root or bone of a character moves (a sprinter's body about
// 12, a fast punch's hand about 15); an output moving one faster is a diverging model's.
inline constexpr double kMaxSaneSpeed = 40.0;

struct ControllerOptions {
  MoeOptions network;
  bool bidirectional = true;       // blend toward the goal-centric predictions
  bool foot_ik = true;             // lock feet from predicted contacts
  double max_hip_drop = 0.1;       // foot IK may lower the body by this part of the leg (foot_ik.h)
  bool hold_foot_rotation = true;  // a biped's foot in contact keeps its world rotation (foot_ik.h)
  // Toe tips within this height (metres) of the floor are planted (foot_ik.h; 0: never; e.g.
  // kToePlantHeight). The floor is the lowest toe tip of the context's last second. Off by
  // default: with the IK fed back, the shift that holding the toes takes pulls the body off the
  // network's motion (LaFAN1 validation: L2P at 30 frames 2.51 against 2.29; RESULTS.md 0f).
  double toe_plant_height = 0.0;
  // Whether planted toes are part of the pose the network reads next frame (with
  // foot_ik_feedback), or (false) are planted on the output alone, after the feet were locked
  // on the pose the network reads: the network then keeps its motion and only the output's
  // legs move (LaFAN1 validation: foot skate -24 % at 120 frames for +0.7 % L2P; RESULTS.md 0i).
  bool toe_plant_feedback = true;
  // Whether the network reads the pose after foot IK next frame, or (false) its own prediction,
  // foot IK then only shaping the output. Not fed back, the network's feet wander off their locks
  // until the locks are dragged along at their limit, and planted feet slide (RESULTS.md 0g).
  bool foot_ik_feedback = true;
  // A predicted contact takes hold of its foot only once the network moves that foot no faster
  // than these speeds (m/s: in full up to the first, not at all from the second; {0, 0}: at any
  // speed): the network's contacts often rise while its foot is still landing (foot_ik.h,
  // RESULTS.md section 0).
  double foot_touchdown_speed[2] = {2.0, 4.0};
  // With foot IK, toe tips are kept at or above the floor: the lower of the context's (the lowest
  // toe tip of its last second, as for toe planting) and the keyframe's lowest toe tip, so that a
  // key that stands lower (stepping down) is still reached (foot_ik.h).
  bool keep_toes_above_floor = true;
  bool restore_bone_lengths = true;
  double blend_in = 0.1;  // output blends into the key over this part of a segment
  // For a caller that generates a whole segment before showing it (generate_sequence, as mib
  // generate --spread-arrival and mib eval --compare-arrival-spread run it): the output is not
  // blended into a full key (blend_in); the caller instead corrects the segment's frames with
  // finish_segment() once the key is reached, the difference between the key and the pose
  // arrived at growing in over the whole segment (arrival_spread.h). Off for a streaming caller,
  // whose output must reach the key as it goes.
  bool spread_arrival_error = false;
  // With foot IK, for a caller that generates a whole segment before showing it and passes it to
  // finish_segment() (generate_sequence, mib generate, mib eval): each foot's runs of frames on
  // the floor are planted at one place each and the shift that takes is made up while the foot
  // is in the air; a foot the network slides or the body outruns over a run steps instead
  // (segment_foot_plants.h). A streaming caller, which never calls finish_segment(), is not
  // affected.
  bool plant_feet_over_segment = true;
  // With foot IK, a foot the network has in contact is not blended toward the key's while it
  // stays in contact, and catches up while it is in the air; from halfway through the blend a
  // foot still planted is moved on, so that it reaches the key's by the key's frame.
  bool blend_feet_in_air = true;
  // Seconds over which the output eases from the motion before a segment (the context, or the
  // key just reached) into the network's: the difference between the two, carried on at the
  // motion's velocity, decays (to 10 % at this time) instead of popping (0: no easing).
  double inertialization = 0.25;
  double effector_blend_in = 0.25;   // a partial key's correction blends in over this last part
  double foot_release = 0.1;         // feet unlock over this last part of a segment
  double trajectory_control = 0.75;  // tau: how strongly a path replaces the predicted keys
  // Without a user path, steer along a default path to each keyframe: a cubic from the current
  // root (position, velocity, facing) to the key's root, as the reference's authoring tool steers
  // along the spline through its keyframes. The network learned its trajectory as an input it is
  // given (the reference's training passes the true future trajectory), so without any path it
  // would only extrapolate the context's motion.
  bool auto_path = true;
  double style_control = 0.75;     // how strongly a segment's style replaces predicted styles
  int phase_warmup_frames = 30;    // context frames that bootstrap the phases (0: none)
  int phase_warmup_passes = 1;     // times the warm-up runs through those frames
  float phase_warmup_pull = 0.5f;  // the phase update's pull toward predictions in the warm-up
};

// How far the prediction was from a key when it was reached, before the correction onto it.
struct ReachError {
  // Mean over the key's pinned joints (a full key: the posture bones; a partial key: the root bone
  // when pinned and the effectors with a rotation) of the world position error and rotation angle.
  double position_m = 0.0;
  double rotation_rad = 0.0;
  int pinned = 0;  // the joints those means are over (0: none)
  // Distance of the key's effectors to their target positions: mean and largest.
  double effector_m = 0.0;
  double effector_max_m = 0.0;
  int effectors = 0;
  // After the correction: the largest distance of a constrained joint to its target (rounding
  // when every target was within reach of its limb).
  double residual_m = 0.0;
};

class InBetweeningController {
 public:
  // `model` must outlive the controller and pass validate_model().
  explicit InBetweeningController(const RuntimeModel& model, ControllerOptions options = {});
  // With a copy of `network` (made for `model`; options.network is then ignored): controllers
  // made from one network share its 16-bit weight copy instead of each making its own.
  InBetweeningController(const RuntimeModel& model, ControllerOptions options,
                         const MoeNetwork& network);
  // The foot locker points into the controller: neither copied nor moved (hold it by pointer).
  InBetweeningController(const InBetweeningController&) = delete;
  InBetweeningController& operator=(const InBetweeningController&) = delete;

  // The model's skeleton in metres (build context sequences from this skeleton's clips).
  const Skeleton& skeleton() const { return skeleton_; }
  const SkeletonProfile& profile() const { return model_->profile; }
  const std::vector<int>& bone_joints() const { return model_->bone_joints; }
  const FeatureLayout& layout() const { return layout_; }
  double fps() const { return model_->profile.frame_rate; }

  // Begins at `frame` of `context` (a sequence of the model's skeleton at the model's frame
  // rate, e.g. built by build_motion_sequence): the pose, the bones' velocities, the roots of the
  // past second, the past contacts; the clock restarts at 0. False with *error when the
  // sequence does not fit the model.
  bool start(const MotionSequence& context, int frame, std::string* error);

  // The keyframe to reach `frames` (>= 1) frames from now, moving in `style` (S weights; empty
  // keeps the current style). False with *error for a bad request, e.g. an effector that is not
  // one of end_effectors(), given twice, on a limb another effector's limb moves, not finite, or
  // out of reach of its limb in the key pose.
  bool set_target(const KeyPose& key, int frames, std::span<const float> style, std::string* error);
  // Adds an end-effector target to the keyframe ahead (replacing one on the same joint), with the
  // checks of set_target. False with *error without a keyframe ahead.
  bool set_effector(const EffectorTarget& target, std::string* error);
  // The joints that may be effectors (effector_ik.h: the model's hands and feet).
  const std::vector<int>& end_effectors() const { return effectors_.joints(); }
  const EffectorSolver& effector_solver() const { return effectors_; }
  // Trajectory control along a path (empty: none). The path is sampled at the controller's clock.
  // Replaces the automatic path to the keyframes.
  void set_path(RootPath path) { path_ = std::move(path); }

  // Advances one frame toward the target; does nothing without a target with frames left.
  void step();

  // For a caller that generates a segment before showing it, on the frame its key was reached:
  // corrects `frames`, the output poses of the segment's steps (the last one the key's frame,
  // left as it is), with `contacts` the held_contacts() of each. With
  // options.spread_arrival_error and a full key, the arrival error is spread over the segment
  // (arrival_spread.h; a partial key is constrained as it goes, with effector_blend_in); then,
  // with options.plant_feet_over_segment and foot IK, the feet are planted over the segment
  // (segment_foot_plants.h). Does nothing before the key is reached. False when the sizes are
  // not the segment's.
  bool finish_segment(std::span<GlobalPose> frames, std::span<const std::vector<float>> contacts);

  // step() in two halves, for running many characters' networks together (a batch): begin_step()
  // advances the trajectory and encodes the network input (false, doing nothing, without a
  // target); the caller computes output = network(input()) for this model, then finish_step()
  // applies it. step() is begin_step(), this controller's own network, finish_step().
  bool begin_step();
  const Eigen::VectorXf& input() const { return x_; }
  void finish_step(const Eigen::VectorXf& output);

  int frame() const { return frame_; }  // frames since start()
  int frames_to_target() const { return target_frame_ - frame_; }
  bool has_target() const { return target_frame_ > frame_; }

  // The pose to show (blend-in applied) and the autoregressive state's pose.
  const GlobalPose& pose() const { return output_pose_; }
  // A world pose of skeleton() (metres) as local joint transforms in the model's clip units
  // (e.g. centimetres): what a BVH of the model's skeleton stores. Allocates the result.
  Pose clip_pose(const GlobalPose& pose) const;
  const GlobalPose& state_pose() const { return state_pose_; }
  const RootTransform& root() const { return root_; }
  // Smoothed predicted contacts of the last step (one per profile sensor).
  std::span<const float> contacts() const { return series_.contacts(series_.pivot()); }
  // The contacts the output holds (one per profile sensor): those of contacts() as foot IK held
  // the feet (let go toward a key; not yet taken hold of a foot the network still moves fast);
  // contacts() without foot IK.
  std::span<const float> held_contacts() const { return held_contacts_; }
  // Phases at now (P channels).
  PhaseSample phase(int channel) const { return series_.phase(series_.pivot(), channel); }
  // The reach error of the prediction at the last keyframe reached (before the state was set to
  // the keyframe, or corrected onto a partial one); valid after the step that reached it.
  const ReachError& last_reach_error() const { return reach_error_; }
  // The state's pose on the frame of the last keyframe reached, as the network brought it there:
  // before it was set to the keyframe (or corrected onto a partial one); the start pose before the
  // first.
  const GlobalPose& arrival_pose() const { return arrival_pose_; }
  // Steps since start() whose network output no character could take (not finite, or
  // moving the root or a bone faster than kMaxSaneSpeed, or a bone out of the body's reach): the
  // model diverged, and the last sane output was used instead. 0 for a healthy model.
  int diverged_frames() const { return diverged_frames_; }
  // The gate weights of the last step.
  const Eigen::VectorXf& gate() const { return network_.gate(); }

 private:
  // Loads everything but the phases from `context` at `frame`: pose, bones, roots, contacts.
  void load_context(const MotionSequence& context, int frame);
  void set_target_state(const KeyPose& key);
  // Fills an empty partial pose, solves the effectors into the pose; false when one is out of
  // reach there.
  bool prepare_key(KeyPose* key, std::string* error) const;
  // Moves `pose` the fraction `weight` toward a partial key's constraints (met at 1).
  void constrain(double weight, GlobalPose* pose) const;
  ReachError measure_reach(const GlobalPose& pose) const;
  void choose_released_feet();
  void set_bones_from_pose(const GlobalPose& pose, std::span<const Vec3> velocities);
  void encode(double time_to_target);
  void run_network(double time_to_target);
  // y_'s posture block from the change a residual-posture model predicts (posture_residual.h).
  void add_posture_residual();
  // `pull`: how far the phase moves from the advanced one toward the predicted one (0.5: the
  // reference's midpoint).
  void update_phases(bool shift_contacts, float pull);
  void apply_path_and_style();
  // Whether y_ is an output a character could take (diverged_frames()); decodes into ego_bones_.
  bool output_is_sane();
  // The output pose: `base` (the state, or the state with foot IK), blended into the key.
  void compose_output(const GlobalPose& base);
  // Eases `pose` from the motion shown before this segment into the prediction (inertialization).
  void inertialize(GlobalPose* pose);

  const RuntimeModel* model_;
  ControllerOptions options_;
  FeatureLayout layout_;
  Skeleton skeleton_;
  MoeNetwork network_;
  PoseAssembler assembler_;
  FootLocker feet_;
  // Toe planting on the output alone (toe_plant_feedback false): a second locker with no
  // contacts, applied to a copy of the state after feet_.
  FootLocker output_toes_;
  bool output_toes_on_ = false;
  std::vector<float> no_contacts_;
  EffectorSolver effectors_;
  std::vector<ContactSensor> sensors_;
  int root_joint_ = -1;
  std::vector<char> in_body_;  // the root bone and every joint below it

  // State.
  ControlSeries series_;
  RootTransform root_;
  Vec3 root_velocity_ = Vec3::Zero();
  std::vector<BoneState> bones_;
  GlobalPose state_pose_;
  GlobalPose output_pose_;
  int frame_ = 0;

  // The segment.
  KeyPose key_;
  TargetState target_;
  int segment_start_ = 0;
  int target_frame_ = 0;
  GlobalPose segment_start_pose_;  // the output on the segment's first frame
  std::vector<float> segment_style_;
  bool have_segment_style_ = false;
  RootPath path_;
  // The automatic path of the segment: a cubic Hermite from (start, start velocity) at
  // `path_t0_` to (end, end velocity) at `path_t1_` (seconds on the controller's clock), facing
  // turning from `path_yaw0_` to `path_yaw1_`; beyond the end it goes on at the end velocity.
  PathPoint auto_path_at(double time) const;
  // Keeps the feet above the context's floor, or (`with_key`) the lower of it and the key's
  // (keep_toes_above_floor).
  void choose_toe_floor(bool with_key);
  double path_t0_ = 0.0, path_t1_ = 1.0, path_yaw0_ = 0.0, path_yaw1_ = 0.0;
  Vec3 path_p0_ = Vec3::Zero(), path_v0_ = Vec3::Zero(), path_p1_ = Vec3::Zero(),
       path_v1_ = Vec3::Zero();
  ReachError reach_error_;
  GlobalPose arrival_pose_;
  Eigen::VectorXf last_sane_output_;  // the network's, model mean before the first
  double body_reach_ = 0.0;           // metres: the furthest joint from the root bone, along bones
  double context_floor_ = 0.0;        // metres: the lowest toe tip of the context's last second
  std::vector<double> foot_blend_;    // per foot: how far it has been blended toward the key
  int diverged_frames_ = 0;

  // Scratch buffers (sized once).
  CharacterState current_;
  TrajectoryState trajectory_;
  Eigen::VectorXf x_, y_;
  std::vector<BoneState> ego_bones_, goal_bones_;
  std::vector<TrajectoryKey> ego_keys_, goal_keys_;
  std::vector<float> key_styles_;
  std::vector<float> contact_values_;
  std::vector<char> release_;     // per contact: unlocks toward the key (its foot is constrained)
  std::vector<float> foot_hold_;  // per contact: how firmly its foot is held this frame
  std::vector<float> held_contacts_;
  GlobalPose foot_pose_;  // the state after foot IK, without foot_ik_feedback
  // The last two output poses, and the offsets from them the first prediction of a segment had
  // (rotation vectors per bone, the root bone's position) that inertialize() fades out.
  GlobalPose previous_output_, earlier_output_;
  std::vector<Vec3> inertia_rotations_;
  Vec3 inertia_position_ = Vec3::Zero();
  std::vector<PhaseUpdate> phase_updates_;
};

}  // namespace mib

#endif  // MIB_RUNTIME_CONTROLLER_H_
