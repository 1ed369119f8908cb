// skeleton_mismatch(): whether a user's skeleton is the character a model was trained on.
#include <algorithm>
#include <string>
#include <vector>

#include "mib/runtime/model.h"

namespace mib {
namespace {

// Joints whose rest offset only places the character: the root, joints with translation
// channels (the file's translations replace their offsets) and the profile's root bone with its
// ancestors (e.g. the Bandai Namco rigs' Hips below a world-anchored joint_Root, whose offset
// differs from take to take).
std::vector<char> placement_joints(const Skeleton& skeleton, const std::string& root_bone) {
  std::vector<char> placement(static_cast<size_t>(skeleton.num_joints()), 0);
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    placement[static_cast<size_t>(j)] = j == 0 || skeleton.has_translation_channels(j);
  }
  for (int j = skeleton.find(root_bone); j >= 0; j = skeleton.joint(j).parent) {
    placement[static_cast<size_t>(j)] = 1;
  }
  return placement;
}

// The largest distance of a rest-pose joint from its nearest placement joint (parents come
// first): the size of the character's shape.
double skeleton_extent(const Skeleton& skeleton, const std::vector<char>& placement) {
  std::vector<Vec3> positions(static_cast<size_t>(skeleton.num_joints()), Vec3::Zero());
  double extent = 0.0;
  for (int j = 1; j < skeleton.num_joints(); ++j) {
    if (placement[static_cast<size_t>(j)]) continue;
    const int parent = skeleton.joint(j).parent;
    positions[static_cast<size_t>(j)] =
        positions[static_cast<size_t>(parent)] + skeleton.joint(j).offset;
    extent = std::max(extent, positions[static_cast<size_t>(j)].norm());
  }
  return extent;
}

}  // namespace

std::string skeleton_mismatch(const RuntimeModel& model, const Skeleton& skeleton,
                              double relative_tolerance) {
  const Skeleton& expected = model.skeleton;
  if (skeleton.num_joints() != expected.num_joints()) {
    return "the skeleton has " + std::to_string(skeleton.num_joints()) + " joints, the model's " +
           std::to_string(expected.num_joints());
  }
  const std::vector<char> placement = placement_joints(expected, model.profile.root_bone);
  const double tolerance = relative_tolerance * skeleton_extent(expected, placement);
  for (int j = 0; j < expected.num_joints(); ++j) {
    const Joint& want = expected.joint(j);
    const Joint& have = skeleton.joint(j);
    if (have.name != want.name) {
      return "joint " + std::to_string(j) + " is " + have.name + ", the model's is " + want.name;
    }
    if (have.parent != want.parent) {
      const auto parent_name = [](const Skeleton& s, int parent) {
        if (parent < 0) return std::string("none");
        if (parent < s.num_joints()) return s.joint(parent).name;
        std::string index = "#";
        index += std::to_string(parent);
        return index;
      };
      return "joint " + want.name + " has parent " + parent_name(skeleton, have.parent) +
             ", the model's has " + parent_name(expected, want.parent);
    }
    if (placement[static_cast<size_t>(j)]) continue;
    const double difference = (have.offset - want.offset).norm();
    if (!(difference <= tolerance)) {
      return "joint " + want.name + "'s rest offset differs from the model's by " +
             std::to_string(difference) + " (tolerance " + std::to_string(tolerance) + ")";
    }
  }
  return "";
}

}  // namespace mib
