#include "mib/authoring/keys_generation.h"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>

#include "mib/authoring/style_names.h"
#include "mib/core/rotation.h"
#include "mib/offline/error.h"
#include "mib/runtime/effector_ik.h"
#include "mib/runtime/root_path.h"
#include "mib/runtime/sequence_generator.h"

namespace mib {
namespace {

// Moves a key pose so that its root lands on `root` (positions, rotations and velocities turned
// about the vertical).
void re_root(const RootTransform& root, KeyPose* key) {
  const Quat turn = root.rotation * key->root.rotation.conjugate();
  for (size_t j = 0; j < key->pose.positions.size(); ++j) {
    key->pose.positions[j] = turn * (key->pose.positions[j] - key->root.position) + root.position;
    key->pose.rotations[j] = (turn * key->pose.rotations[j]).normalized();
  }
  for (Vec3& v : key->velocities) v = turn * v;
  key->root = root;
}

RootTransform placement_root(const Placement& place, const RootTransform& start) {
  RootTransform root;
  root.position = Vec3(place.x, 0.0, place.z);
  root.rotation = quat_from_yaw(degrees_to_radians(place.facing_deg));
  if (place.relative) {
    root.position = start.point_to_world(root.position);
    root.position.y() = 0.0;
    root.rotation = (start.rotation * root.rotation).normalized();
  }
  return root;
}

std::string joined(const Skeleton& skeleton, const std::vector<int>& joints) {
  std::string list;
  for (int j : joints) list += (list.empty() ? "" : ", ") + skeleton.joint(j).name;
  return list.empty() ? std::string("none") : list;
}

// A key's pinned joints and effectors onto `key` (world, metres). Throws Error naming the key for
// a joint the model does not have or cannot constrain, listing those it can.
void resolve_constraints(const RuntimeModel& model, const KeySpec& spec,
                         const RootTransform& start_root, const std::string& where, KeyPose* key) {
  const Skeleton& skeleton = model.skeleton;
  const std::vector<int> effectors = end_effector_joints(skeleton, model.profile);
  const int root_bone = skeleton.find(model.profile.root_bone);
  std::vector<int> pinnable = {root_bone};
  pinnable.insert(pinnable.end(), effectors.begin(), effectors.end());
  auto is_effector = [&](int j) {
    return std::find(effectors.begin(), effectors.end(), j) != effectors.end();
  };
  if (spec.joints) {
    if (key->pose.positions.empty()) {
      throw Error(fmt::format("{}.joints: pins joints of the key's pose, but it has none", where));
    }
    key->partial = true;
    for (const std::string& name : *spec.joints) {
      const int j = skeleton.find(name);
      if (j < 0) {
        throw Error(fmt::format(
            "{}.joints: no joint \"{}\" in the model's skeleton (the joints a key can pin: {})",
            where, name, joined(skeleton, pinnable)));
      }
      if (j == root_bone) {
        key->pin_root_bone = true;
      } else if (is_effector(j)) {
        EffectorTarget target;
        target.joint = j;
        target.position = key->pose.positions[static_cast<size_t>(j)];
        target.match_rotation = true;
        target.rotation = key->pose.rotations[static_cast<size_t>(j)];
        key->effectors.push_back(target);
      } else {
        throw Error(fmt::format(
            "{}.joints: \"{}\" cannot be pinned (the joints a key can pin: {}; the model fills in "
            "the others)",
            where, name, joined(skeleton, pinnable)));
      }
    }
  }
  const bool relative = spec.place && spec.place->relative;
  for (const EffectorSpec& e : spec.effectors) {
    const int j = skeleton.find(e.joint);
    if (j < 0 || !is_effector(j)) {
      throw Error(fmt::format("{}.effectors: {} (the model's end effectors: {})", where,
                              j < 0
                                  ? fmt::format("no joint \"{}\" in the model's skeleton", e.joint)
                                  : fmt::format("\"{}\" is not an end effector", e.joint),
                              joined(skeleton, effectors)));
    }
    EffectorTarget target;
    target.joint = j;
    target.position = Vec3(e.x, e.y, e.z);
    if (relative) target.position = start_root.point_to_world(target.position);
    key->effectors.push_back(target);
  }
}

// "walk.bvh:30", "walk.bvh:30 [Hips, Foot_L] + Hand_R", "place + Hand_R".
std::string key_label(const KeySpec& spec) {
  std::string label;
  if (spec.has_pose()) {
    label = fmt::format("{}:{}{}", std::filesystem::path(spec.pose.clip).filename().string(),
                        spec.pose.frame, spec.pose.mirror ? ":mirror" : "");
    if (spec.joints) {
      std::string list;
      for (const std::string& j : *spec.joints) list += (list.empty() ? "" : ", ") + j;
      label += " [" + list + "]";
    }
  } else {
    label = "place";
  }
  for (const EffectorSpec& e : spec.effectors) label += " + " + e.joint;
  return label;
}

std::shared_ptr<CatmullRomPath> world_path(const KeysFile& plan, const RootTransform& start_root) {
  std::vector<RootPathPoint> points;
  for (const PathPointSpec& p : plan.path_points) {
    RootPathPoint point;
    point.time = p.time_s;
    point.position = Vec3(p.x, 0.0, p.z);
    if (p.facing_deg) point.facing = degrees_to_radians(*p.facing_deg);
    if (plan.path_relative) {
      point.position = start_root.point_to_world(point.position);
      point.position.y() = 0.0;
      const Vec3 forward = start_root.forward();
      if (point.facing) *point.facing += std::atan2(forward.x(), forward.z());
    }
    points.push_back(point);
  }
  return std::make_shared<CatmullRomPath>(std::move(points));
}

}  // namespace

KeysGeneration generate_from_keys(const RuntimeModel& model, const KeysFile& plan,
                                  const KeysGenerationOptions& options, ClipFrameCache* clips) {
  if (options.context < 0) throw Error("the context must be >= 0 frames");
  if (plan.keys.empty()) throw Error(fmt::format("{}: no keys", plan.path));
  const std::string prefix = plan.path.empty() ? std::string() : plan.path + ": ";
  const std::string source = options.start_name.empty() ? prefix + "start" : options.start_name;
  const double fps = model.profile.frame_rate;

  const int start_frame = clips->frame_of(plan.start, source);
  const MotionSequence& context = clips->get(plan.start, source).sequence;
  const RootTransform start_root = context.roots.roots[static_cast<size_t>(start_frame)];

  std::vector<SequenceKey> keys;
  std::vector<std::string> wheres;
  for (size_t k = 0; k < plan.keys.size(); ++k) {
    const KeySpec& spec = plan.keys[k];
    std::string where = options.key_name;
    if (where.empty()) {
      where = spec.line > 0 && !plan.path.empty()
                  ? fmt::format("{}:{}: keys[{}]", plan.path, spec.line, k)
                  : fmt::format("{}keys[{}]", prefix, k);
    }
    SequenceKey key;
    if (spec.has_pose()) {
      const int frame = clips->frame_of(spec.pose, where);
      key.pose = key_pose_at_frame(clips->get(spec.pose, where).sequence, model.bone_joints, frame);
      if (spec.place) re_root(placement_root(*spec.place, start_root), &key.pose);
    } else {
      // No pose: the controller takes its own pose at the segment's start, moved onto the place.
      if (!spec.place) throw Error(fmt::format("{}: a key without a pose needs a place", where));
      key.pose.partial = true;
      key.pose.root = placement_root(*spec.place, start_root);
    }
    resolve_constraints(model, spec, start_root, where, &key.pose);
    key.frame = static_cast<int>(std::lround(spec.time_s * fps));
    const int previous = keys.empty() ? 0 : keys.back().frame;
    if (key.frame <= previous) {
      throw Error(fmt::format("{}: time {} s is less than one frame after the previous key", where,
                              spec.time_s));
    }
    key.style = resolve_style_weights(model, spec.style, where);
    keys.push_back(std::move(key));
    wheres.push_back(where);
  }

  ControllerOptions controller_options;
  controller_options.foot_ik = options.foot_ik;
  if (options.plant_toes) {
    controller_options.toe_plant_height = kToePlantHeight;
    controller_options.toe_plant_feedback = false;
  }
  controller_options.bidirectional = options.bidirectional;
  controller_options.spread_arrival_error = options.spread_arrival_error;
  controller_options.plant_feet_over_segment = options.plant_feet_over_segment;
  if (plan.trajectory_control) controller_options.trajectory_control = *plan.trajectory_control;
  if (options.trajectory_control)
    controller_options.trajectory_control = *options.trajectory_control;
  InBetweeningController controller(model, controller_options);
  if (!plan.path_points.empty()) {
    auto path = world_path(plan, start_root);
    controller.set_path([path](double t) { return path->at(t); });
  }

  const auto begin = std::chrono::steady_clock::now();
  GeneratedSequence generated;
  std::string error;
  if (!generate_sequence(&controller, context, start_frame, keys, &generated, &error)) {
    if (generated.failed_key >= 0) {
      // The key's own name and line instead of the generator's "key N: ".
      const std::string own = fmt::format("key {}: ", generated.failed_key + 1);
      if (error.rfind(own, 0) == 0) error = error.substr(own.size());
      throw Error(fmt::format("{}: {}", wheres[static_cast<size_t>(generated.failed_key)], error));
    }
    throw Error(fmt::format("{}{}", prefix.empty() ? std::string("generate: ") : prefix, error));
  }
  KeysGeneration out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  out.generated_steps = static_cast<int>(generated.frames.size()) - 1;
  out.diverged_frames = controller.diverged_frames();
  out.reach = generated.reach;
  out.skeleton_metres = controller.skeleton();

  out.clip.skeleton = model.skeleton;
  out.clip.frame_time = 1.0 / fps;
  const double unit = model.profile.unit_scale;
  const int first_context = std::max(0, start_frame - options.context);
  out.context_frames = start_frame - first_context;
  for (int f = first_context; f < start_frame; ++f) {
    const Pose& metres = context.clip.frames[static_cast<size_t>(f)];
    out.world_frames.push_back(forward_kinematics(out.skeleton_metres, metres));
    out.contacts.emplace_back();
    Pose pose = metres;
    for (Vec3& t : pose.translations) t /= unit;
    out.clip.frames.push_back(std::move(pose));
  }
  for (size_t f = 0; f < generated.frames.size(); ++f) {
    out.clip.frames.push_back(controller.clip_pose(generated.frames[f]));
    out.world_frames.push_back(generated.frames[f]);
    out.contacts.push_back(f < generated.contacts.size() ? generated.contacts[f]
                                                         : std::vector<float>());
  }
  for (size_t k = 0; k < keys.size(); ++k) {
    out.key_frames.push_back(keys[k].frame + out.context_frames);
    out.key_labels.push_back(fmt::format("key {}: {}", k + 1, key_label(plan.keys[k])));
  }
  return out;
}

}  // namespace mib
