#include "mib/core/feature_layout.h"

#include <algorithm>

namespace mib {
namespace {

// Root values are stored as pos.xz, dir.xz, vel.xz.
constexpr const char* kRootValueOrder[kRootValues] = {"pos.x", "pos.z", "dir.x",
                                                      "dir.z", "vel.x", "vel.z"};
constexpr const char* kBoneValueNames[kBoneValues] = {"pos.x", "pos.y", "pos.z", "fwd.x",
                                                      "fwd.y", "fwd.z", "up.x",  "up.y",
                                                      "up.z",  "vel.x", "vel.y", "vel.z"};

// Lays blocks out one after the other.
class Packer {
 public:
  FeatureBlock add(const char* name, int items, int item_size) {
    FeatureBlock block;
    block.name = name;
    block.offset = offset_;
    block.items = item_size > 0 ? items : 0;
    block.item_size = items > 0 ? item_size : 0;
    offset_ += block.size();
    return block;
  }
  int size() const { return offset_; }

 private:
  int offset_ = 0;
};

std::string name_or_index(const std::vector<std::string>& names, size_t expected, int index) {
  return names.size() == expected ? names[index] : std::to_string(index);
}

}  // namespace

FeatureLayout::FeatureLayout(const FeatureDims& dims) : dims_(dims) {
  dims_.joints = std::max(dims_.joints, 0);
  dims_.contacts = std::max(dims_.contacts, 0);
  dims_.phase_channels = std::max(dims_.phase_channels, 0);
  dims_.styles = std::max(dims_.styles, 0);
  const int j = dims_.joints;
  const int c = dims_.contacts;
  const int p = dims_.phase_channels;
  const int s = dims_.styles;
  const bool goal = dims_.goal_outputs;

  Packer in;
  input_[static_cast<int>(InputBlock::kTrajectory)] =
      in.add("trajectory", kFeatureKeys, kRootValues + 1 + s);
  input_[static_cast<int>(InputBlock::kPosture)] = in.add("posture", j, kBoneValues);
  input_[static_cast<int>(InputBlock::kTarget)] = in.add("target", j, kBoneValues);
  input_[static_cast<int>(InputBlock::kContacts)] = in.add("contacts", kContactKeys, c);
  input_[static_cast<int>(InputBlock::kPhases)] = in.add("phases", kFeatureKeys, 2 * p);
  input_size_ = in.size();

  Packer out;
  output_[static_cast<int>(OutputBlock::kRoot)] = out.add("root", 1, kRootValues);
  output_[static_cast<int>(OutputBlock::kGoalRoot)] =
      out.add("goal_root", goal ? 1 : 0, kRootValues);
  output_[static_cast<int>(OutputBlock::kRootStyle)] = out.add("root_style", 1, s);
  output_[static_cast<int>(OutputBlock::kTrajectory)] =
      out.add("trajectory", kFutureKeys, kRootValues + (goal ? 0 : s));
  output_[static_cast<int>(OutputBlock::kGoalTrajectory)] =
      out.add("goal_trajectory", goal ? kFutureKeys : 0, kRootValues + s);
  output_[static_cast<int>(OutputBlock::kPosture)] = out.add("posture", j, kBoneValues);
  output_[static_cast<int>(OutputBlock::kGoalPosture)] =
      out.add("goal_posture", goal ? j : 0, kBoneValues);
  output_[static_cast<int>(OutputBlock::kContacts)] = out.add("contacts", 1, c);
  output_[static_cast<int>(OutputBlock::kPhaseUpdate)] =
      out.add("phase_update", kPhaseUpdateKeys, 4 * p);
  output_size_ = out.size();
}

std::vector<std::string> input_labels(const FeatureLayout& layout, const FeatureNames& names) {
  const FeatureDims& d = layout.dims();
  std::vector<std::string> labels;
  labels.reserve(layout.input_size());
  auto style = [&](int s) { return "style[" + name_or_index(names.styles, d.styles, s) + "]"; };
  for (int k = 0; k < kFeatureKeys; ++k) {
    const std::string key = "traj[" + std::to_string(k) + "].";
    for (const char* value : kRootValueOrder) labels.push_back(key + value);
    labels.push_back(key + "time");
    for (int s = 0; s < d.styles; ++s) labels.push_back(key + style(s));
  }
  for (const char* block : {"posture", "target"}) {
    for (int j = 0; j < d.joints; ++j) {
      const std::string bone =
          std::string(block) + "[" + name_or_index(names.bones, d.joints, j) + "].";
      for (const char* value : kBoneValueNames) labels.push_back(bone + value);
    }
  }
  for (int k = 0; k < kContactKeys; ++k) {
    for (int c = 0; c < d.contacts; ++c) {
      labels.push_back("contacts[" + std::to_string(k) + "][" +
                       name_or_index(names.contacts, d.contacts, c) + "]");
    }
  }
  for (int k = 0; k < kFeatureKeys; ++k) {
    for (int c = 0; c < d.phase_channels; ++c) {
      const std::string key = "phase[" + std::to_string(k) + "][" + std::to_string(c) + "].";
      labels.push_back(key + "x");
      labels.push_back(key + "y");
    }
  }
  return labels;
}

std::vector<std::string> output_labels(const FeatureLayout& layout, const FeatureNames& names) {
  const FeatureDims& d = layout.dims();
  std::vector<std::string> labels;
  labels.reserve(layout.output_size());
  auto style = [&](int s) { return "style[" + name_or_index(names.styles, d.styles, s) + "]"; };
  for (const char* value : kRootValueOrder) labels.push_back(std::string("root.") + value);
  if (d.goal_outputs) {
    for (const char* value : kRootValueOrder) labels.push_back(std::string("goal_root.") + value);
  }
  for (int s = 0; s < d.styles; ++s) labels.push_back("root." + style(s));
  for (const bool goal : {false, true}) {
    if (goal && !d.goal_outputs) continue;
    const bool with_style = (goal == d.goal_outputs);
    for (int k = kFirstFutureKey; k < kFirstFutureKey + kFutureKeys; ++k) {
      const std::string key = std::string(goal ? "goal_traj[" : "traj[") + std::to_string(k) + "].";
      for (const char* value : kRootValueOrder) labels.push_back(key + value);
      if (with_style) {
        for (int s = 0; s < d.styles; ++s) labels.push_back(key + style(s));
      }
    }
  }
  for (const char* block : {"posture", "goal_posture"}) {
    if (std::string(block) == "goal_posture" && !d.goal_outputs) continue;
    for (int j = 0; j < d.joints; ++j) {
      const std::string bone =
          std::string(block) + "[" + name_or_index(names.bones, d.joints, j) + "].";
      for (const char* value : kBoneValueNames) labels.push_back(bone + value);
    }
  }
  for (int c = 0; c < d.contacts; ++c) {
    labels.push_back("contacts[" + name_or_index(names.contacts, d.contacts, c) + "]");
  }
  for (int k = kFirstPhaseUpdateKey; k < kFirstPhaseUpdateKey + kPhaseUpdateKeys; ++k) {
    for (int c = 0; c < d.phase_channels; ++c) {
      const std::string key = "phase_update[" + std::to_string(k) + "][" + std::to_string(c) + "].";
      for (const char* value : {"x", "y", "amp", "freq"}) labels.push_back(key + value);
    }
  }
  return labels;
}

}  // namespace mib
