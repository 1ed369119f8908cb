#include "mib/runtime/controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mib/core/character_root.h"
#include "mib/core/clip_ops.h"
#include "mib/core/easing.h"
#include "mib/core/input_encoder.h"
#include "mib/core/output_decoder.h"
#include "mib/core/posture_residual.h"
#include "mib/core/rotation.h"
#include "mib/runtime/arrival_spread.h"
#include "mib/runtime/segment_foot_plants.h"

namespace mib {
namespace {

Vec3 lerp(const Vec3& a, const Vec3& b, double t) { return a + t * (b - a); }

// Spherical interpolation of unit vectors (falls back to a normalised lerp when they are
// (anti)parallel).
Vec3 slerp_direction(const Vec3& a, const Vec3& b, double t) {
  const double cos_angle = std::clamp(a.dot(b), -1.0, 1.0);
  if (cos_angle > 0.9995 || cos_angle < -0.9995) {
    const Vec3 v = lerp(a, b, t);
    return v.squaredNorm() > 1e-12 ? Vec3(v.normalized()) : a;
  }
  const double angle = std::acos(cos_angle);
  const double s = std::sin(angle);
  return (std::sin((1.0 - t) * angle) / s) * a + (std::sin(t * angle) / s) * b;
}

Quat yaw_rotation(const Vec3& direction, const Quat& fallback) {
  if (direction.x() * direction.x() + direction.z() * direction.z() < 1e-12) return fallback;
  return quat_from_yaw(std::atan2(direction.x(), direction.z()));
}

constexpr double kHighestFloor = 0.1;  // metres above the ground plane

// The reference's contact smoothing: a symmetric cubic ease around 0.5.
float smooth_contact(float value) {
  const float x = std::clamp(value, 0.0f, 1.0f);
  if (x < 0.5f) return 0.5f * (2.0f * x) * (2.0f * x) * (2.0f * x);
  const float y = 2.0f - 2.0f * x;
  return 1.0f - 0.5f * y * y * y;
}

}  // namespace

KeyPose key_pose_at_frame(const MotionSequence& sequence, std::span<const int> bone_joints,
                          int frame) {
  KeyPose key;
  key.pose = sequence.poses[static_cast<size_t>(frame)];
  key.root = sequence.roots.roots[static_cast<size_t>(frame)];
  std::vector<BoneState> bones(bone_joints.size());
  bone_states_at_frame(sequence, bone_joints, frame, bones);
  key.velocities.resize(bones.size());
  for (size_t b = 0; b < bones.size(); ++b) key.velocities[b] = bones[b].velocity;
  return key;
}

InBetweeningController::InBetweeningController(const RuntimeModel& model, ControllerOptions options)
    : InBetweeningController(model, options, MoeNetwork(model, options.network)) {}

InBetweeningController::InBetweeningController(const RuntimeModel& model, ControllerOptions options,
                                               const MoeNetwork& network)
    : model_(&model),
      options_(options),
      layout_(model.dims),
      skeleton_(model.skeleton),
      network_(network) {
  options_.network = network.options();
  for (int j = 0; j < skeleton_.num_joints(); ++j) {
    Joint& joint = skeleton_.mutable_joint(j);
    joint.offset *= model.profile.unit_scale;
    if (joint.end_site) *joint.end_site *= model.profile.unit_scale;
  }
  root_joint_ = skeleton_.find(model.profile.root_bone);
  std::string error;
  resolve_contact_sensors(model.profile, skeleton_, &sensors_, &error);
  assembler_ = PoseAssembler(skeleton_, model.bone_joints);
  feet_ = FootLocker(skeleton_, model.profile, sensors_, &assembler_);
  feet_.lock_rotation = options_.hold_foot_rotation;
  feet_.toe_plant_height = options_.toe_plant_height;
  feet_.max_hip_drop = options_.max_hip_drop;
  feet_.touchdown_speed[0] = options_.foot_touchdown_speed[0];
  feet_.touchdown_speed[1] = options_.foot_touchdown_speed[1];
  feet_.frame_rate = model.profile.frame_rate;
  feet_.network_sees_result = options_.foot_ik_feedback;
  output_toes_on_ =
      options_.toe_plant_height > 0.0 && !options_.toe_plant_feedback && options_.foot_ik_feedback;
  if (output_toes_on_) {
    feet_.toe_plant_height = 0.0;
    output_toes_ = FootLocker(skeleton_, model.profile, sensors_, &assembler_);
    output_toes_.toe_plant_height = options_.toe_plant_height;
    output_toes_.max_hip_drop = options_.max_hip_drop;
    output_toes_.network_sees_result = false;
  }
  effectors_ = EffectorSolver(skeleton_, model.profile, &assembler_);
  in_body_.assign(static_cast<size_t>(skeleton_.num_joints()), 0);
  if (root_joint_ >= 0) {
    in_body_[static_cast<size_t>(root_joint_)] = 1;
    for (int j = root_joint_ + 1; j < skeleton_.num_joints(); ++j) {
      const int parent = skeleton_.joint(j).parent;
      if (parent >= 0 && in_body_[static_cast<size_t>(parent)])
        in_body_[static_cast<size_t>(j)] = 1;
    }
  }

  const FeatureDims& d = model.dims;
  series_ = ControlSeries(d, model.profile.frame_rate);
  bones_.resize(static_cast<size_t>(d.joints));
  ego_bones_.resize(static_cast<size_t>(d.joints));
  inertia_rotations_.assign(static_cast<size_t>(d.joints), Vec3::Zero());
  goal_bones_.resize(static_cast<size_t>(d.joints));
  ego_keys_.resize(kFutureKeys);
  goal_keys_.resize(kFutureKeys);
  key_styles_.assign(static_cast<size_t>(kPhaseUpdateKeys * d.styles), 0.0f);
  contact_values_.assign(static_cast<size_t>(d.contacts), 0.0f);
  release_.assign(static_cast<size_t>(d.contacts), 1);
  foot_hold_.assign(static_cast<size_t>(d.contacts), 1.0f);
  foot_blend_.assign(static_cast<size_t>(feet_.num_feet()), 0.0);
  held_contacts_.assign(static_cast<size_t>(d.contacts), 0.0f);
  no_contacts_.assign(static_cast<size_t>(d.contacts), 0.0f);
  phase_updates_.resize(static_cast<size_t>(kPhaseUpdateKeys * d.phase_channels));
  segment_style_.assign(static_cast<size_t>(d.styles), 0.0f);
  current_.resize(d);
  trajectory_.styles.assign(static_cast<size_t>(kFeatureKeys * d.styles), 0.0f);
  target_.resize(d.joints);
  x_.setZero(layout_.input_size());
  y_.setZero(layout_.output_size());
  last_sane_output_ = model.weights.output_mean;
  // The furthest a joint can be from the root bone along the skeleton's bones.
  std::vector<double> along(static_cast<size_t>(skeleton_.num_joints()), 0.0);
  for (int j = 0; j < skeleton_.num_joints(); ++j) {
    const int parent = skeleton_.joint(j).parent;
    if (parent < 0 || !in_body_[static_cast<size_t>(j)] || j == root_joint_) continue;
    along[static_cast<size_t>(j)] =
        along[static_cast<size_t>(parent)] + skeleton_.joint(j).offset.norm();
    body_reach_ = std::max(body_reach_, along[static_cast<size_t>(j)]);
  }
  const int n = skeleton_.num_joints();
  state_pose_.positions.assign(static_cast<size_t>(n), Vec3::Zero());
  state_pose_.rotations.assign(static_cast<size_t>(n), Quat::Identity());
  output_pose_ = state_pose_;
  key_.pose = state_pose_;
  key_.velocities.assign(static_cast<size_t>(d.joints), Vec3::Zero());
}

Pose InBetweeningController::clip_pose(const GlobalPose& pose) const {
  Pose local = inverse_kinematics_local(skeleton_, pose);
  for (Vec3& t : local.translations) t /= model_->profile.unit_scale;
  return local;
}

void InBetweeningController::set_bones_from_pose(const GlobalPose& pose,
                                                 std::span<const Vec3> velocities) {
  for (size_t b = 0; b < bones_.size(); ++b) {
    const size_t j = static_cast<size_t>(model_->bone_joints[b]);
    BoneState& bone = bones_[b];
    bone.position = pose.positions[j];
    bone.forward = pose.rotations[j] * Vec3::UnitZ();
    bone.up = pose.rotations[j] * Vec3::UnitY();
    bone.velocity = b < velocities.size() ? velocities[b] : Vec3::Zero();
  }
}

void InBetweeningController::load_context(const MotionSequence& context, int frame) {
  const double fps = context.fps();
  const double now = frame / fps;
  for (int i = 0; i < series_.samples(); ++i) {
    const double t = now + series_.sample_time(i);
    series_.root(i) = context.roots.root_at_time(t);
    series_.velocity(i) = context.roots.velocity_at_time(t);
  }
  const int n = context.num_frames();
  for (int i = 0; i <= series_.pivot(); ++i) {
    const int f = reflect_index(frame - (series_.pivot() - i), n);
    std::span<float> c = series_.contacts(i);
    const std::vector<float>& source = context.contacts[static_cast<size_t>(f)];
    for (size_t s = 0; s < c.size() && s < source.size(); ++s) c[s] = source[s];
  }
  state_pose_ = context.poses[static_cast<size_t>(frame)];
  bone_states_at_frame(context, model_->bone_joints, frame, bones_);
  root_ = context.roots.roots[static_cast<size_t>(frame)];
  root_velocity_ = context.roots.velocities[static_cast<size_t>(frame)];
}

void InBetweeningController::set_target_state(const KeyPose& key) {
  target_.root = key.root;
  for (size_t b = 0; b < target_.bones.size(); ++b) {
    const size_t j = static_cast<size_t>(model_->bone_joints[b]);
    BoneState& bone = target_.bones[b];
    bone.position = key.pose.positions[j];
    bone.forward = key.pose.rotations[j] * Vec3::UnitZ();
    bone.up = key.pose.rotations[j] * Vec3::UnitY();
    bone.velocity = b < key.velocities.size() ? key.velocities[b] : Vec3::Zero();
  }
}

bool InBetweeningController::start(const MotionSequence& context, int frame, std::string* error) {
  if (context.clip.skeleton.num_joints() != skeleton_.num_joints()) {
    *error = "the context has " + std::to_string(context.clip.skeleton.num_joints()) +
             " joints, the model's skeleton " + std::to_string(skeleton_.num_joints());
    return false;
  }
  for (int j = 0; j < skeleton_.num_joints(); ++j) {
    if (context.clip.skeleton.joint(j).name != skeleton_.joint(j).name) {
      *error = "joint " + std::to_string(j) + " of the context is " +
               context.clip.skeleton.joint(j).name + ", the model's is " + skeleton_.joint(j).name;
      return false;
    }
  }
  if (frame < 0 || frame >= context.num_frames()) {
    *error = "context frame " + std::to_string(frame) + " is outside 0.." +
             std::to_string(context.num_frames() - 1);
    return false;
  }
  if (std::abs(context.fps() - fps()) > 1e-3 * fps()) {
    *error = "the context runs at " + std::to_string(context.fps()) + " fps, the model at " +
             std::to_string(fps());
    return false;
  }
  series_.fill(context.roots.roots[static_cast<size_t>(frame)], segment_style_, {});
  // Teacher-forced warm-up: the network steps through the context frames before `frame`, aiming
  // at `frame` itself (a real future pose, as in training), and only its phase updates are kept.
  // This bootstraps the phase manifold from the motion instead of starting at zero amplitude.
  // The network reads phases from 1 s back, more than a benchmark's 10 context frames give: the
  // whole past second is then taken to be the periodic motion the warm-up ended on (zero
  // amplitude there is a state training never showed the gating network; the warm-up's own first
  // steps, from nothing, are its worst estimates).
  if (model_->dims.phase_channels > 0 && options_.phase_warmup_frames > 0) {
    const KeyPose aim = key_pose_at_frame(context, model_->bone_joints, frame);
    set_target_state(aim);
    const int first = std::max(0, frame - options_.phase_warmup_frames);
    for (int pass = 0; pass < options_.phase_warmup_passes; ++pass) {
      for (int g = first; g < frame; ++g) {
        load_context(context, g);
        run_network(static_cast<double>(frame - g) / fps());
        update_phases(false, options_.phase_warmup_pull);
      }
    }
    if (frame > first) series_.extrapolate_past_phases(series_.pivot());
  }
  if (frame > 0) {
    load_context(context, frame - 1);
    earlier_output_ = state_pose_;
  }
  load_context(context, frame);
  if (frame == 0) earlier_output_ = state_pose_;
  previous_output_ = state_pose_;
  output_pose_ = state_pose_;
  arrival_pose_ = state_pose_;  // sized now, so that reaching a key allocates nothing
  foot_pose_ = state_pose_;
  // Toes are planted near the floor the context stood on: the lowest toe tip of its last second
  // (characters differ: the tips of LaFAN1's skeleton rest 2 cm above the ground plane, Bandai
  // Namco's 4 cm), never higher than kHighestFloor above the ground plane.
  if (feet_.num_feet() > 0) {
    double lowest = kHighestFloor;
    for (int g = std::max(0, frame - static_cast<int>(std::lround(fps()))); g <= frame; ++g) {
      lowest = std::min(lowest, feet_.lowest_toe_tip(context.poses[static_cast<size_t>(g)]));
    }
    feet_.floor_height = lowest;
    output_toes_.floor_height = lowest;
    context_floor_ = lowest;
  }
  choose_toe_floor(false);
  feet_.reset(state_pose_);
  if (output_toes_on_) output_toes_.reset(state_pose_);
  const std::span<const float> context_contacts = contacts();
  std::copy(context_contacts.begin(), context_contacts.end(), held_contacts_.begin());
  frame_ = 0;
  segment_start_ = 0;
  target_frame_ = 0;
  reach_error_ = {};
  last_sane_output_ = model_->weights.output_mean;
  diverged_frames_ = 0;
  return true;
}

bool InBetweeningController::prepare_key(KeyPose* key, std::string* error) const {
  if (!key->root.position.allFinite() || !key->root.rotation.coeffs().allFinite()) {
    *error = "the keyframe's root is not finite";
    return false;
  }
  if (key->partial && key->pose.positions.empty() && key->pose.rotations.empty()) {
    // No reference pose: the character's own pose now, turned and moved onto the key's root.
    const Quat turn = (key->root.rotation * root_.rotation.conjugate()).normalized();
    key->pose = state_pose_;
    for (size_t j = 0; j < key->pose.positions.size(); ++j) {
      key->pose.positions[j] =
          turn * (state_pose_.positions[j] - root_.position) + key->root.position;
      key->pose.rotations[j] = (turn * state_pose_.rotations[j]).normalized();
    }
    key->velocities.clear();
  }
  if (key->pose.positions.size() != static_cast<size_t>(skeleton_.num_joints()) ||
      key->pose.rotations.size() != static_cast<size_t>(skeleton_.num_joints())) {
    *error = "the keyframe pose has " + std::to_string(key->pose.positions.size()) +
             " joints, the model's skeleton " + std::to_string(skeleton_.num_joints());
    return false;
  }
  if (!key->partial && key->pin_root_bone) {
    *error = "pin_root_bone is for partial keys (a full key pins every bone)";
    return false;
  }
  if (!effectors_.check(key->effectors, error)) return false;
  if (key->velocities.size() != bones_.size()) key->velocities.assign(bones_.size(), Vec3::Zero());
  // The effectors solved into the key pose: the network's target agrees with them, and a full key
  // (met exactly at its frame) meets them too. Limbs do not overlap (check()), so each limb's top
  // stays where the pose has it while the others are solved.
  for (const EffectorTarget& e : key->effectors) {
    // A joint pinned where the pose has it is met, however straight its limb (the solver keeps a
    // limb at most 99.9% stretched, so it is then met to that at the key).
    const size_t j = static_cast<size_t>(e.joint);
    if ((key->pose.positions[j] - e.position).squaredNorm() < 1e-18) {
      if (e.match_rotation && quat_angle_between(key->pose.rotations[j], e.rotation) > 1e-9) {
        effectors_.solve(e, 1.0, key->root.forward(), &key->pose);
      }
      continue;
    }
    const double short_by = effectors_.shortfall(e, key->pose);
    if (short_by > 1e-4) {
      const int top = effectors_.limb_top(e.joint);
      char metres[32];
      std::snprintf(metres, sizeof(metres), "%.3f", short_by);
      *error = "effector " + skeleton_.joint(e.joint).name + " cannot reach its target: " + metres +
               " m out of the reach of its limb (from " + skeleton_.joint(top).name +
               ") in the key pose";
      return false;
    }
    effectors_.solve(e, 1.0, key->root.forward(), &key->pose);
  }
  return true;
}

void InBetweeningController::choose_toe_floor(bool with_key) {
  double floor = -std::numeric_limits<double>::infinity();
  if (options_.keep_toes_above_floor && feet_.num_feet() > 0) {
    floor = context_floor_;
    // A partial key's pose is the controller's own, not where the key stands.
    if (with_key && !key_.partial &&
        key_.pose.positions.size() == static_cast<size_t>(skeleton_.num_joints())) {
      floor = std::min(floor, feet_.lowest_toe_tip(key_.pose));
    }
  }
  feet_.toe_floor = floor;
  output_toes_.toe_floor = floor;
}

void InBetweeningController::choose_released_feet() {
  // Locked feet unlock toward a key whose feet will be moved onto it: every foot of a full key or
  // of one whose root bone is pinned (the body is carried there), else only feet with a target.
  for (size_t c = 0; c < release_.size(); ++c) {
    bool release = !key_.partial || key_.pin_root_bone;
    for (const EffectorTarget& e : key_.effectors) {
      release = release || (c < sensors_.size() && sensors_[c].joint == e.joint);
    }
    release_[c] = release ? 1 : 0;
  }
}

bool InBetweeningController::set_effector(const EffectorTarget& target, std::string* error) {
  if (!has_target()) {
    *error = "no keyframe ahead to constrain (set a target first)";
    return false;
  }
  KeyPose key = key_;
  auto same = std::find_if(key.effectors.begin(), key.effectors.end(),
                           [&](const EffectorTarget& e) { return e.joint == target.joint; });
  if (same != key.effectors.end()) {
    *same = target;
  } else {
    key.effectors.push_back(target);
  }
  if (!prepare_key(&key, error)) return false;
  key_ = std::move(key);
  set_target_state(key_);
  choose_released_feet();
  return true;
}

bool InBetweeningController::set_target(const KeyPose& key, int frames,
                                        std::span<const float> style, std::string* error) {
  if (frames < 1) {
    *error = "a keyframe must lie at least one frame ahead, got " + std::to_string(frames);
    return false;
  }
  if (!style.empty() && style.size() != segment_style_.size()) {
    *error = "the style has " + std::to_string(style.size()) + " weights, the model " +
             std::to_string(segment_style_.size());
    return false;
  }
  KeyPose prepared = key;
  if (!prepare_key(&prepared, error)) return false;
  key_ = std::move(prepared);
  set_target_state(key_);
  choose_released_feet();
  choose_toe_floor(true);
  segment_start_ = frame_;
  segment_start_pose_ = output_pose_;
  target_frame_ = frame_ + frames;
  // The automatic path: from where the character is and how it moves to the key's root. A key
  // without velocities (unknown) is passed at the segment's average velocity.
  path_t0_ = frame_ / fps();
  path_t1_ = target_frame_ / fps();
  path_p0_ = Vec3(root_.position.x(), 0.0, root_.position.z());
  path_v0_ = Vec3(root_velocity_.x(), 0.0, root_velocity_.z());
  path_p1_ = Vec3(key_.root.position.x(), 0.0, key_.root.position.z());
  const Vec3 hips_velocity = key_.velocities.empty() ? Vec3::Zero() : key_.velocities[0];
  const bool key_moves = std::any_of(key_.velocities.begin(), key_.velocities.end(),
                                     [](const Vec3& v) { return v.squaredNorm() > 0.0; });
  path_v1_ = key_moves ? Vec3(hips_velocity.x(), 0.0, hips_velocity.z())
                       : Vec3((path_p1_ - path_p0_) / (path_t1_ - path_t0_));
  const Vec3 f0 = root_.forward();
  const Vec3 f1 = key_.root.forward();
  path_yaw0_ = std::atan2(f0.x(), f0.z());
  path_yaw1_ = std::atan2(f1.x(), f1.z());
  have_segment_style_ = !style.empty();
  if (have_segment_style_) std::copy(style.begin(), style.end(), segment_style_.begin());
  return true;
}

void InBetweeningController::run_network(double time_to_target) {
  encode(time_to_target);
  network_.predict(x_, y_);
  if (model_->posture_residual) add_posture_residual();
}

void InBetweeningController::add_posture_residual() {
  from_posture_residual(layout_, std::span<const float>(x_.data(), static_cast<size_t>(x_.size())),
                        std::span<float>(y_.data(), static_cast<size_t>(y_.size())));
}

void InBetweeningController::encode(double time_to_target) {
  current_.root = root_;
  current_.root_velocity = root_velocity_;
  std::copy(bones_.begin(), bones_.end(), current_.bones.begin());
  series_.key_contacts(current_.contacts);
  series_.key_phases(current_.phases);
  series_.keys(&trajectory_.keys, trajectory_.styles);
  encode_input(layout_, current_, trajectory_, target_, time_to_target, x_);
}

void InBetweeningController::update_phases(bool shift_contacts, float pull) {
  const int channels = model_->dims.phase_channels;
  if (shift_contacts || channels > 0) series_.shift_phases_and_contacts();
  if (channels == 0) return;
  decode_phase_update(layout_, y_, phase_updates_);
  const double dt = 1.0 / fps();
  for (int k = 0; k < kPhaseUpdateKeys; ++k) {
    const int sample = series_.key_sample(kFirstPhaseUpdateKey + k);
    for (int c = 0; c < channels; ++c) {
      apply_phase_update(phase_updates_[static_cast<size_t>(k * channels + c)], dt, pull,
                         &series_.phase(sample, c));
    }
  }
}

PathPoint InBetweeningController::auto_path_at(double time) const {
  PathPoint p;
  const double h = path_t1_ - path_t0_;
  if (time >= path_t1_) {
    p.position = path_p1_ + (time - path_t1_) * path_v1_;
    p.velocity = path_v1_;
    p.direction = Vec3(std::sin(path_yaw1_), 0.0, std::cos(path_yaw1_));
    return p;
  }
  const double s = std::clamp((time - path_t0_) / h, 0.0, 1.0);
  const double s2 = s * s;
  const double s3 = s2 * s;
  p.position = (2 * s3 - 3 * s2 + 1) * path_p0_ + (s3 - 2 * s2 + s) * h * path_v0_ +
               (-2 * s3 + 3 * s2) * path_p1_ + (s3 - s2) * h * path_v1_;
  p.velocity = ((6 * s2 - 6 * s) * path_p0_ + (3 * s2 - 4 * s + 1) * h * path_v0_ +
                (-6 * s2 + 6 * s) * path_p1_ + (3 * s2 - 2 * s) * h * path_v1_) /
               h;
  const double turn = std::remainder(path_yaw1_ - path_yaw0_, 2.0 * kPi);
  const double yaw = path_yaw0_ + (3 * s2 - 2 * s3) * turn;
  p.direction = Vec3(std::sin(yaw), 0.0, std::cos(yaw));
  return p;
}

void InBetweeningController::apply_path_and_style() {
  const double tau = options_.trajectory_control;
  const float style_tau = static_cast<float>(options_.style_control);
  const bool steer = path_ || (options_.auto_path && has_target());
  for (int i = series_.pivot(); i < series_.samples(); ++i) {
    if (steer) {
      const double time = (frame_ + 1) / fps() + series_.sample_time(i);
      const PathPoint p = path_ ? path_(time) : auto_path_at(time);
      RootTransform& root = series_.root(i);
      root.position = lerp(root.position, Vec3(p.position.x(), 0.0, p.position.z()), tau);
      const Vec3 dir = slerp_direction(root.forward(), p.direction.normalized(), tau);
      root.rotation = yaw_rotation(dir, root.rotation);
      series_.velocity(i) = lerp(series_.velocity(i), p.velocity, tau);
    }
    if (have_segment_style_) {
      std::span<float> s = series_.style(i);
      for (size_t k = 0; k < s.size(); ++k) s[k] += style_tau * (segment_style_[k] - s[k]);
    }
  }
}

void InBetweeningController::step() {
  if (!begin_step()) return;
  network_.predict(x_, y_);
  finish_step(y_);
}

bool InBetweeningController::begin_step() {
  if (!has_target()) return false;
  series_.shift_trajectory();
  apply_path_and_style();
  encode((target_frame_ - frame_) / fps());
  return true;
}

bool InBetweeningController::output_is_sane() {
  if (!y_.allFinite()) return false;
  RootPrediction next;
  if (!decode_root(layout_, y_, root_, &next)) return false;
  const double dt = 1.0 / fps();
  if ((next.root.position - root_.position).norm() > kMaxSaneSpeed * dt) return false;
  if (!decode_posture(layout_, y_, next.root, ego_bones_)) return false;
  // Bones are placed relative to the ground under the body: the root bone stands about a leg
  // above it, every other joint at most body_reach_ from the root bone.
  const double radius = 3.0 * body_reach_ + 1.0;
  for (const BoneState& bone : ego_bones_) {
    if ((bone.position - next.root.position).norm() > radius) return false;
    if (bone.velocity.norm() > kMaxSaneSpeed) return false;
  }
  return true;
}

void InBetweeningController::finish_step(const Eigen::VectorXf& output) {
  if (&output != &y_) y_ = output;
  if (model_->posture_residual) add_posture_residual();
  // A model driven far off its training data can diverge, its outputs growing frame after frame
  // until they overflow. An output no character could take (not finite, the root moving faster
  // than kMaxSaneSpeed, a bone far outside the body's reach) is replaced by the last sane one,
  // which moves the character on as the frame before did, and counted.
  if (output_is_sane()) {
    last_sane_output_ = y_;
  } else {
    y_ = last_sane_output_;
    ++diverged_frames_;
  }
  const double fps_value = fps();
  const double duration = target_frame_ - segment_start_;
  const double elapsed = frame_ + 1 - segment_start_;
  double w = std::clamp(elapsed / duration, 0.0, 1.0);
  w = (options_.bidirectional && model_->dims.goal_outputs) ? w * w : 0.0;

  // Root: ego in the current root's frame, goal in the target's.
  RootPrediction ego_root, goal_root;
  decode_root(layout_, y_, root_, &ego_root);
  goal_root = ego_root;
  if (model_->dims.goal_outputs) decode_goal_root(layout_, y_, target_.root, &goal_root);
  RootTransform next_root;
  next_root.position = lerp(ego_root.root.position, goal_root.root.position, w);
  next_root.rotation = ego_root.root.rotation.slerp(w, goal_root.root.rotation).normalized();
  const Vec3 next_velocity = lerp(ego_root.velocity, goal_root.velocity, w);
  series_.root(series_.pivot()) = next_root;
  series_.velocity(series_.pivot()) = next_velocity;

  // Future keys.
  decode_trajectory(layout_, y_, next_root, ego_keys_);
  if (model_->dims.goal_outputs) {
    decode_goal_trajectory(layout_, y_, target_.root, goal_keys_);
  } else {
    std::copy(ego_keys_.begin(), ego_keys_.end(), goal_keys_.begin());
  }
  for (int k = 0; k < kFutureKeys; ++k) {
    const TrajectoryKey& e = ego_keys_[static_cast<size_t>(k)];
    const TrajectoryKey& g = goal_keys_[static_cast<size_t>(k)];
    const int sample = series_.key_sample(kFirstFutureKey + k);
    RootTransform& root = series_.root(sample);
    root.position = lerp(e.position, g.position, w);
    root.rotation = yaw_rotation(slerp_direction(e.direction, g.direction, w), root.rotation);
    series_.velocity(sample) = lerp(e.velocity, g.velocity, w);
  }
  if (model_->dims.styles > 0) {
    decode_key_styles(layout_, y_, key_styles_);
    const int styles = model_->dims.styles;
    for (int k = 0; k < kPhaseUpdateKeys; ++k) {
      std::span<float> s = series_.style(series_.key_sample(kTrajectoryPivot + k));
      for (int i = 0; i < styles; ++i) {
        s[static_cast<size_t>(i)] =
            std::clamp(key_styles_[static_cast<size_t>(k * styles + i)], 0.0f, 1.0f);
      }
    }
  }

  // Posture: average the integrated and the predicted position (reference section 6.2 D).
  decode_posture(layout_, y_, next_root, ego_bones_);
  if (model_->dims.goal_outputs) {
    decode_goal_posture(layout_, y_, target_, goal_bones_);
  } else {
    std::copy(ego_bones_.begin(), ego_bones_.end(), goal_bones_.begin());
  }
  for (size_t b = 0; b < bones_.size(); ++b) {
    const BoneState& e = ego_bones_[b];
    const BoneState& g = goal_bones_[b];
    BoneState& bone = bones_[b];
    const Vec3 velocity = lerp(e.velocity, g.velocity, w);
    const Vec3 predicted = lerp(e.position, g.position, w);
    bone.position = 0.5 * (bone.position + velocity / fps_value) + 0.5 * predicted;
    bone.forward = slerp_direction(e.forward, g.forward, w);
    bone.up = slerp_direction(e.up, g.up, w);
    bone.velocity = velocity;
  }

  // Contacts and phases.
  decode_contacts(layout_, y_, contact_values_);
  update_phases(true, kPhaseStepPull);
  std::span<float> contacts = series_.contacts(series_.pivot());
  for (size_t c = 0; c < contacts.size(); ++c) contacts[c] = smooth_contact(contact_values_[c]);
  series_.interpolate_future_keys();

  root_ = next_root;
  root_velocity_ = next_velocity;
  ++frame_;

  assembler_.assemble(bones_, options_.restore_bone_lengths, &state_pose_);
  GlobalPose* shown = &state_pose_;  // the pose the output is made from
  const bool foot_ik = options_.foot_ik && feet_.num_feet() > 0;
  if (foot_ik && !options_.foot_ik_feedback) {
    foot_pose_ = state_pose_;  // same sizes: copies without allocating
    shown = &foot_pose_;
  }
  inertialize(shown);
  if (foot_ik) {
    // Feet unlock toward the end of a segment so that the keyframe's feet can be reached.
    const double left = (target_frame_ - frame_) / duration;
    const double release =
        options_.foot_release > 0.0 ? std::clamp(left / options_.foot_release, 0.0, 1.0) : 1.0;
    for (size_t c = 0; c < contact_values_.size(); ++c) {
      foot_hold_[c] = release_[c] ? static_cast<float>(release) : 1.0f;
      contact_values_[c] = contacts[c] * foot_hold_[c];
    }
    feet_.apply(contact_values_, shown, foot_hold_);
    if (output_toes_on_) {
      foot_pose_ = state_pose_;  // same sizes: copies without allocating
      shown = &foot_pose_;
      output_toes_.apply(no_contacts_, shown, foot_hold_);
    }
  }
  std::copy(contacts.begin(), contacts.end(), held_contacts_.begin());
  if (foot_ik) {
    for (int i = 0; i < feet_.num_feet(); ++i) {
      held_contacts_[static_cast<size_t>(feet_.foot_sensor(i))] = feet_.held_contact(i);
    }
  }
  // The network sees the final pose next frame (keeping its own velocities).
  for (size_t b = 0; b < bones_.size(); ++b) {
    const size_t j = static_cast<size_t>(model_->bone_joints[b]);
    bones_[b].position = state_pose_.positions[j];
    bones_[b].forward = state_pose_.rotations[j] * Vec3::UnitZ();
    bones_[b].up = state_pose_.rotations[j] * Vec3::UnitY();
  }

  if (frame_ == target_frame_) {
    reach_error_ = measure_reach(*shown);
    arrival_pose_ = *shown;
    if (!key_.partial) {
      // Arrive: the state becomes the keyframe (the network's velocities are kept where the key
      // has none).
      for (size_t b = 0; b < bones_.size(); ++b) {
        const size_t j = static_cast<size_t>(model_->bone_joints[b]);
        state_pose_.positions[j] = key_.pose.positions[j];
        state_pose_.rotations[j] = key_.pose.rotations[j];
        bones_[b].position = key_.pose.positions[j];
        bones_[b].forward = key_.pose.rotations[j] * Vec3::UnitZ();
        bones_[b].up = key_.pose.rotations[j] * Vec3::UnitY();
        if (key_.velocities[b].squaredNorm() > 0.0) bones_[b].velocity = key_.velocities[b];
      }
      root_ = key_.root;
      series_.root(series_.pivot()) = key_.root;
    } else {
      // Arrive at a partial key: the state is corrected onto its constraints; the free joints and
      // the velocities stay the network's.
      constrain(1.0, &state_pose_);
      for (size_t b = 0; b < bones_.size(); ++b) {
        const size_t j = static_cast<size_t>(model_->bone_joints[b]);
        bones_[b].position = state_pose_.positions[j];
        bones_[b].forward = state_pose_.rotations[j] * Vec3::UnitZ();
        bones_[b].up = state_pose_.rotations[j] * Vec3::UnitY();
      }
      if (key_.pin_root_bone) {
        root_ = key_.root;
        series_.root(series_.pivot()) = key_.root;
      }
    }
    double residual = 0.0;
    for (const EffectorTarget& e : key_.effectors) {
      residual = std::max(
          residual, (state_pose_.positions[static_cast<size_t>(e.joint)] - e.position).norm());
    }
    if (key_.partial && key_.pin_root_bone) {
      const size_t r = static_cast<size_t>(root_joint_);
      residual = std::max(residual, (state_pose_.positions[r] - key_.pose.positions[r]).norm());
    }
    reach_error_.residual_m = residual;
    feet_.reset(state_pose_);
    if (output_toes_on_) output_toes_.reset(state_pose_);
    shown = &state_pose_;  // the key as arrived at
  }
  compose_output(*shown);
  std::swap(earlier_output_, previous_output_);
  previous_output_ = output_pose_;  // same sizes: copies without allocating
}

void InBetweeningController::inertialize(GlobalPose* pose) {
  if (options_.inertialization <= 0.0) return;
  const int steps = frame_ - segment_start_ - 1;  // steps of this segment before this one
  const size_t root = static_cast<size_t>(model_->bone_joints[0]);
  if (steps == 0) {
    // The motion shown so far, carried on one frame at its velocity, against the prediction.
    for (size_t b = 0; b < bones_.size(); ++b) {
      const size_t j = static_cast<size_t>(model_->bone_joints[b]);
      const Quat turn = previous_output_.rotations[j] * earlier_output_.rotations[j].conjugate();
      const Quat expected = (turn * previous_output_.rotations[j]).normalized();
      const Eigen::AngleAxisd offset((expected * pose->rotations[j].conjugate()).normalized());
      inertia_rotations_[b] = offset.angle() * offset.axis();
    }
    inertia_position_ = 2.0 * previous_output_.positions[root] - earlier_output_.positions[root] -
                        pose->positions[root];
  }
  // A critically damped decay, (1 + u) e^-u, at 10 % after `inertialization` seconds.
  const double u = 3.89 * steps / (options_.inertialization * fps());
  const double weight = (1.0 + u) * std::exp(-u);
  if (weight < 1e-3) return;
  for (size_t b = 0; b < bones_.size(); ++b) {
    const Vec3 offset = weight * inertia_rotations_[b];
    const double angle = offset.norm();
    if (angle < 1e-9) continue;
    const size_t j = static_cast<size_t>(model_->bone_joints[b]);
    pose->rotations[j] =
        (Quat(Eigen::AngleAxisd(angle, offset / angle)) * pose->rotations[j]).normalized();
  }
  pose->positions[root] += weight * inertia_position_;
  assembler_.update_descendants(model_->bone_joints[0], pose);
}

ReachError InBetweeningController::measure_reach(const GlobalPose& pose) const {
  ReachError error;
  auto add_pinned = [&](size_t j) {
    error.position_m += (pose.positions[j] - key_.pose.positions[j]).norm();
    error.rotation_rad += quat_angle_between(pose.rotations[j], key_.pose.rotations[j]);
    ++error.pinned;
  };
  if (!key_.partial) {
    for (int j : model_->bone_joints) add_pinned(static_cast<size_t>(j));
  } else {
    if (key_.pin_root_bone) add_pinned(static_cast<size_t>(root_joint_));
    for (const EffectorTarget& e : key_.effectors) {
      if (e.match_rotation) add_pinned(static_cast<size_t>(e.joint));
    }
  }
  if (error.pinned > 0) {
    error.position_m /= error.pinned;
    error.rotation_rad /= error.pinned;
  }
  for (const EffectorTarget& e : key_.effectors) {
    const double d = (pose.positions[static_cast<size_t>(e.joint)] - e.position).norm();
    error.effector_m += d;
    error.effector_max_m = std::max(error.effector_max_m, d);
    ++error.effectors;
  }
  if (error.effectors > 0) error.effector_m /= error.effectors;
  return error;
}

void InBetweeningController::constrain(double weight, GlobalPose* pose) const {
  const double w = std::clamp(weight, 0.0, 1.0);
  const size_t r = static_cast<size_t>(root_joint_);
  const int n = skeleton_.num_joints();
  if (key_.pin_root_bone) {
    // The body is carried with the root bone: every joint below it turns and moves with it.
    const Quat full = (key_.pose.rotations[r] * pose->rotations[r].conjugate()).normalized();
    const Quat turn = Quat::Identity().slerp(w, full).normalized();
    for (int j = root_joint_; j < n; ++j) {
      if (!in_body_[static_cast<size_t>(j)]) continue;
      pose->rotations[static_cast<size_t>(j)] =
          (turn * pose->rotations[static_cast<size_t>(j)]).normalized();
    }
    pose->positions[r] = lerp(pose->positions[r], key_.pose.positions[r], w);
    assembler_.update_descendants(root_joint_, pose);
  } else if (!key_.effectors.empty()) {
    // A free body moves (without turning) by the least that brings every effector within reach of
    // its limb: the network's body may arrive a little off the key's, and a limb cannot make up
    // for that alone. Conflicting limbs (a hand pulling away from pinned feet) share the shift.
    Vec3 shift = Vec3::Zero();
    for (int pass = 0; pass < 3; ++pass) {
      Vec3 step = Vec3::Zero();
      int pulling = 0;
      for (const EffectorTarget& e : key_.effectors) {
        EffectorTarget moved = e;
        moved.position -= shift;
        Vec3 direction;
        const double short_by = effectors_.shortfall(moved, *pose, &direction);
        if (short_by <= 0.0) continue;
        step += (short_by + 1e-4) * direction;
        ++pulling;
      }
      if (pulling == 0) break;
      shift += step / pulling;
    }
    if (shift.squaredNorm() > 0.0) {
      pose->positions[r] += w * shift;
      assembler_.update_descendants(root_joint_, pose);
    }
  }
  const Vec3 forward = key_.root.forward();
  for (const EffectorTarget& e : key_.effectors) effectors_.solve(e, w, forward, pose);
}

void InBetweeningController::compose_output(const GlobalPose& base) {
  output_pose_ = base;
  const double duration = target_frame_ - segment_start_;
  if (key_.partial) {
    const double window = options_.effector_blend_in * duration;
    const double left = target_frame_ - frame_;
    if (window <= 0.0 || left >= window || left <= 0.0) return;
    constrain(smoothstep(1.0 - left / window), &output_pose_);
    return;
  }
  const double window = options_.spread_arrival_error ? 0.0 : options_.blend_in * duration;
  const double left = target_frame_ - frame_;
  if (window <= 0.0 || left >= window || left <= 0.0) {
    std::fill(foot_blend_.begin(), foot_blend_.end(), 0.0);
    return;
  }
  const double t = 1.0 - left / window;
  for (size_t b = 0; b < bones_.size(); ++b) {
    const size_t j = static_cast<size_t>(model_->bone_joints[b]);
    output_pose_.rotations[j] = base.rotations[j].slerp(t, key_.pose.rotations[j]).normalized();
  }
  // Positions follow from the blended rotations below the root bone, so bone lengths hold.
  const size_t root = static_cast<size_t>(model_->bone_joints[0]);
  output_pose_.positions[root] = lerp(base.positions[root], key_.pose.positions[root], t);
  assembler_.update_descendants(model_->bone_joints[0], &output_pose_);
  if (!options_.blend_feet_in_air || !options_.foot_ik) return;
  const std::span<const float> contacts = series_.contacts(series_.pivot());
  for (int i = 0; i < feet_.num_feet(); ++i) {
    double& progress = foot_blend_[static_cast<size_t>(i)];
    progress =
        foot_blend_progress(progress, contacts[static_cast<size_t>(feet_.foot_sensor(i))], t);
    feet_.blend_foot(i, base, key_.pose, progress, &output_pose_);
  }
}

bool InBetweeningController::finish_segment(std::span<GlobalPose> frames,
                                            std::span<const std::vector<float>> contacts) {
  const size_t steps = static_cast<size_t>(target_frame_ - segment_start_);
  if (frames.size() != steps || contacts.size() != steps) return false;
  if (frame_ != target_frame_) return true;
  const bool foot_ik = options_.foot_ik && feet_.num_feet() > 0;
  bool changed = false;
  if (options_.spread_arrival_error && !key_.partial) {
    ArrivalSpreadSetup setup;
    setup.skeleton = &skeleton_;
    setup.assembler = &assembler_;
    setup.root_bone = model_->bone_joints[0];
    if (foot_ik && options_.blend_feet_in_air) setup.feet = &feet_;
    setup.foot_release = options_.foot_release;
    setup.frame_rate = fps();
    ::mib::spread_arrival_error(setup, arrival_pose_, key_.pose, contacts, frames);
    changed = true;
  }
  if (foot_ik && options_.plant_feet_over_segment) {
    SegmentFootPlantsSetup plants;
    plants.feet = &feet_;
    plants.floor = std::isfinite(feet_.toe_floor) ? feet_.toe_floor : feet_.floor_height;
    plants.plant_height = kToePlantHeight;
    plants.frame_rate = fps();
    plant_feet_over_segment(plants, segment_start_pose_, contacts, frames);
    changed = true;
  }
  // The next segment eases out of the motion as it is shown: the corrected frame before the key.
  if (changed && frames.size() >= 2) earlier_output_ = frames[frames.size() - 2];
  return true;
}

}  // namespace mib
