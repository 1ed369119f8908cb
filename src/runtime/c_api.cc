// The C API (mib/mib.h) over the C++ runtime.
#include <algorithm>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "mib/core/kinematics.h"
#include "mib/core/motion_sequence.h"
#include "mib/mib.h"
#include "mib/runtime/controller.h"
#include "mib/runtime/model.h"

struct mib_character {
  mib::RuntimeModel model;
  std::unique_ptr<mib::InBetweeningController> controller;
  bool started = false;
};

namespace {

thread_local std::string g_error;

int fail(int code, std::string message) {
  g_error = std::move(message);
  return code;
}

// Poses from the caller's arrays, in the model skeleton's (file) units.
mib::Clip make_clip(const mib::RuntimeModel& model, const float* rotations,
                    const float* translations, int frames) {
  mib::Clip clip;
  clip.skeleton = model.skeleton;
  clip.frame_time = 1.0 / model.profile.frame_rate;
  const int joints = model.skeleton.num_joints();
  for (int f = 0; f < frames; ++f) {
    mib::Pose pose = mib::rest_pose(model.skeleton);
    for (int j = 0; j < joints; ++j) {
      const long item = static_cast<long>(f) * joints + j;
      const float* q = rotations + item * 4;
      const float* t = translations + item * 3;
      pose.rotations[static_cast<size_t>(j)] = mib::Quat(q[0], q[1], q[2], q[3]).normalized();
      pose.translations[static_cast<size_t>(j)] = mib::Vec3(t[0], t[1], t[2]);
    }
    clip.frames.push_back(std::move(pose));
  }
  return clip;
}

bool finite(const float* values, long count) {
  for (long i = 0; i < count; ++i) {
    if (!(values[i] - values[i] == 0.0f)) return false;
  }
  return true;
}

// mib_set_target and mib_set_partial_target: `pinned` null for a full key.
int set_target(const char* what, mib_character* character, const float* rotations,
               const float* translations, const int* pinned, int pinned_count, int frames_ahead,
               const float* style) {
  const std::string name = what;
  if (!character || !rotations || !translations) {
    return fail(MIB_ERROR_ARGUMENT, name + ": null argument");
  }
  if (!character->started) return fail(MIB_ERROR_STATE, name + ": call mib_start first");
  const long joints = character->model.skeleton.num_joints();
  if (!finite(rotations, joints * 4) || !finite(translations, joints * 3)) {
    return fail(MIB_ERROR_ARGUMENT, name + ": the pose is not finite");
  }
  try {
    // Two identical frames: a target at rest, whose velocities are zero.
    std::vector<float> two_rotations(rotations, rotations + joints * 4);
    two_rotations.insert(two_rotations.end(), rotations, rotations + joints * 4);
    std::vector<float> two_translations(translations, translations + joints * 3);
    two_translations.insert(two_translations.end(), translations, translations + joints * 3);
    const mib::Clip clip =
        make_clip(character->model, two_rotations.data(), two_translations.data(), 2);
    mib::MotionSequence sequence;
    std::string error;
    if (!mib::build_motion_sequence(clip, character->model.profile, {}, &sequence, &error)) {
      return fail(MIB_ERROR_ARGUMENT, "mib_set_target: " + error);
    }
    mib::KeyPose key = mib::key_pose_at_frame(sequence, character->model.bone_joints, 0);
    if (pinned_count > 0 || pinned) {
      key.partial = true;
      const mib::InBetweeningController& c = *character->controller;
      const int root_bone = character->model.skeleton.find(character->model.profile.root_bone);
      for (int i = 0; i < pinned_count; ++i) {
        const int j = pinned[i];
        if (j == root_bone) {
          key.pin_root_bone = true;
        } else if (j >= 0 && j < joints && c.effector_solver().is_effector(j)) {
          mib::EffectorTarget target;
          target.joint = j;
          target.position = key.pose.positions[static_cast<size_t>(j)];
          target.match_rotation = true;
          target.rotation = key.pose.rotations[static_cast<size_t>(j)];
          key.effectors.push_back(target);
        } else {
          return fail(MIB_ERROR_ARGUMENT,
                      name + ": joint " + std::to_string(j) +
                          " cannot be pinned (the root bone and the end effectors can: " +
                          character->model.profile.root_bone + ", " + c.effector_solver().names() +
                          ")");
        }
      }
    }
    std::vector<float> weights;
    if (style) weights.assign(style, style + mib_style_count(character));
    if (!character->controller->set_target(key, frames_ahead, weights, &error)) {
      return fail(MIB_ERROR_ARGUMENT, name + ": " + error);
    }
    return MIB_OK;
  } catch (const std::exception& e) {
    return fail(MIB_ERROR_ARGUMENT, name + ": " + e.what());
  }
}

}  // namespace

extern "C" {

const char* mib_last_error(void) { return g_error.c_str(); }

int mib_create(const char* model_path, mib_character** out) {
  if (model_path == nullptr || out == nullptr) return fail(MIB_ERROR_ARGUMENT, "null argument");
  *out = nullptr;
  try {
    auto character = std::make_unique<mib_character>();
    std::string error;
    if (!mib::read_model(model_path, &character->model, &error)) {
      return fail(MIB_ERROR_FILE, error);
    }
    character->controller = std::make_unique<mib::InBetweeningController>(character->model);
    *out = character.release();
    return MIB_OK;
  } catch (const std::exception& e) {
    return fail(MIB_ERROR_FILE, std::string(model_path) + ": " + e.what());
  }
}

void mib_destroy(mib_character* character) { delete character; }

int mib_joint_count(const mib_character* character) {
  return character ? character->model.skeleton.num_joints() : 0;
}

const char* mib_joint_name(const mib_character* character, int joint) {
  if (!character || joint < 0 || joint >= character->model.skeleton.num_joints()) return nullptr;
  return character->model.skeleton.joint(joint).name.c_str();
}

int mib_joint_parent(const mib_character* character, int joint) {
  if (!character || joint < 0 || joint >= character->model.skeleton.num_joints()) return -1;
  return character->model.skeleton.joint(joint).parent;
}

double mib_frame_rate(const mib_character* character) {
  return character ? character->model.profile.frame_rate : 0.0;
}

double mib_unit_scale(const mib_character* character) {
  return character ? character->model.profile.unit_scale : 0.0;
}

int mib_style_count(const mib_character* character) {
  return character ? static_cast<int>(character->model.style_labels.size()) : 0;
}

const char* mib_style_name(const mib_character* character, int style) {
  if (!character || style < 0 || style >= mib_style_count(character)) return nullptr;
  return character->model.style_labels[static_cast<size_t>(style)].c_str();
}

int mib_rest_pose(const mib_character* character, float* rotations, float* translations) {
  if (!character || !rotations || !translations) {
    return fail(MIB_ERROR_ARGUMENT, "mib_rest_pose: null argument");
  }
  const mib::Skeleton& skeleton = character->model.skeleton;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    const size_t i = static_cast<size_t>(j);
    rotations[4 * i] = 1.0f;
    rotations[4 * i + 1] = rotations[4 * i + 2] = rotations[4 * i + 3] = 0.0f;
    for (int k = 0; k < 3; ++k) {
      translations[3 * i + static_cast<size_t>(k)] =
          static_cast<float>(skeleton.joint(j).offset[k]);
    }
  }
  return MIB_OK;
}

int mib_start(mib_character* character, const float* rotations, const float* translations,
              int frames) {
  if (!character || !rotations || !translations || frames < 1) {
    return fail(MIB_ERROR_ARGUMENT, "mib_start: null argument or frames < 1");
  }
  const long joints = character->model.skeleton.num_joints();
  if (!finite(rotations, frames * joints * 4) || !finite(translations, frames * joints * 3)) {
    return fail(MIB_ERROR_ARGUMENT, "mib_start: the context poses are not finite");
  }
  try {
    const mib::Clip clip = make_clip(character->model, rotations, translations, frames);
    mib::MotionSequence sequence;
    std::string error;
    if (!mib::build_motion_sequence(clip, character->model.profile, {}, &sequence, &error) ||
        !character->controller->start(sequence, sequence.num_frames() - 1, &error)) {
      return fail(MIB_ERROR_ARGUMENT, "mib_start: " + error);
    }
    character->started = true;
    return MIB_OK;
  } catch (const std::exception& e) {
    return fail(MIB_ERROR_ARGUMENT, std::string("mib_start: ") + e.what());
  }
}

int mib_set_target(mib_character* character, const float* rotations, const float* translations,
                   int frames_ahead, const float* style) {
  return set_target("mib_set_target", character, rotations, translations, nullptr, 0, frames_ahead,
                    style);
}

int mib_effector_count(const mib_character* character) {
  return character ? static_cast<int>(character->controller->end_effectors().size()) : 0;
}

int mib_effector_joint(const mib_character* character, int index) {
  if (!character || index < 0 || index >= mib_effector_count(character)) return -1;
  return character->controller->end_effectors()[static_cast<size_t>(index)];
}

int mib_set_partial_target(mib_character* character, const float* rotations,
                           const float* translations, const int* pinned_joints, int pinned_count,
                           int frames_ahead, const float* style) {
  if (pinned_count < 0 || (pinned_count > 0 && !pinned_joints)) {
    return fail(MIB_ERROR_ARGUMENT,
                "mib_set_partial_target: pinned_count < 0, or pinned_joints null with a count");
  }
  static const int kNone = -1;
  return set_target("mib_set_partial_target", character, rotations, translations,
                    pinned_joints ? pinned_joints : &kNone, pinned_count, frames_ahead, style);
}

int mib_set_effector_target(mib_character* character, int joint, const float* position) {
  if (!character || !position) {
    return fail(MIB_ERROR_ARGUMENT, "mib_set_effector_target: null argument");
  }
  if (!finite(position, 3)) {
    return fail(MIB_ERROR_ARGUMENT, "mib_set_effector_target: the position is not finite");
  }
  if (!character->controller->has_target()) {
    return fail(MIB_ERROR_STATE,
                "mib_set_effector_target: no keyframe ahead (call mib_set_target first)");
  }
  try {
    mib::EffectorTarget target;
    target.joint = joint;
    target.position =
        mib::Vec3(position[0], position[1], position[2]) * character->model.profile.unit_scale;
    std::string error;
    if (!character->controller->set_effector(target, &error)) {
      return fail(MIB_ERROR_ARGUMENT, "mib_set_effector_target: " + error);
    }
    return MIB_OK;
  } catch (const std::exception& e) {
    return fail(MIB_ERROR_ARGUMENT, std::string("mib_set_effector_target: ") + e.what());
  }
}

int mib_last_reach_error(const mib_character* character, double* position, double* rotation,
                         double* effector) {
  if (!character) return fail(MIB_ERROR_ARGUMENT, "mib_last_reach_error: null character");
  const mib::ReachError& r = character->controller->last_reach_error();
  const double unit = character->model.profile.unit_scale;
  if (position) *position = r.position_m / unit;
  if (rotation) *rotation = r.rotation_rad;
  if (effector) *effector = r.effector_m / unit;
  return MIB_OK;
}

int mib_step(mib_character* character) {
  if (!character) return fail(MIB_ERROR_ARGUMENT, "mib_step: null character");
  if (!character->controller->has_target()) {
    return fail(MIB_ERROR_STATE, "mib_step: no keyframe ahead (call mib_set_target)");
  }
  character->controller->step();
  return MIB_OK;
}

int mib_frames_to_target(const mib_character* character) {
  return character ? std::max(0, character->controller->frames_to_target()) : 0;
}

int mib_diverged_frames(const mib_character* character) {
  return character ? character->controller->diverged_frames() : 0;
}

int mib_get_pose(const mib_character* character, float* rotations, float* translations) {
  if (!character || !rotations || !translations) {
    return fail(MIB_ERROR_ARGUMENT, "mib_get_pose: null argument");
  }
  if (!character->started) return fail(MIB_ERROR_STATE, "mib_get_pose: call mib_start first");
  const mib::InBetweeningController& c = *character->controller;
  const mib::Pose pose = c.clip_pose(c.pose());
  for (size_t j = 0; j < pose.rotations.size(); ++j) {
    const mib::Quat& q = pose.rotations[j];
    rotations[4 * j] = static_cast<float>(q.w());
    rotations[4 * j + 1] = static_cast<float>(q.x());
    rotations[4 * j + 2] = static_cast<float>(q.y());
    rotations[4 * j + 3] = static_cast<float>(q.z());
  }
  for (size_t j = 0; j < pose.translations.size(); ++j) {
    for (int k = 0; k < 3; ++k) {
      translations[3 * j + static_cast<size_t>(k)] = static_cast<float>(pose.translations[j][k]);
    }
  }
  return MIB_OK;
}

int mib_get_positions(const mib_character* character, float* positions) {
  if (!character || !positions) return fail(MIB_ERROR_ARGUMENT, "mib_get_positions: null argument");
  if (!character->started) return fail(MIB_ERROR_STATE, "mib_get_positions: call mib_start first");
  const mib::GlobalPose& pose = character->controller->pose();
  const double unit = character->model.profile.unit_scale;
  for (size_t j = 0; j < pose.positions.size(); ++j) {
    for (int i = 0; i < 3; ++i)
      positions[3 * j + static_cast<size_t>(i)] = static_cast<float>(pose.positions[j][i] / unit);
  }
  return MIB_OK;
}

}  // extern "C"
