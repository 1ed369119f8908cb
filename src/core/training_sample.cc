#include "mib/core/training_sample.h"

#include <cmath>
#include <utility>

#include "mib/core/input_encoder.h"
#include "mib/core/output_encoder.h"

namespace mib {

int target_frame(int frame, double offset_frames) {
  return frame + static_cast<int>(std::lround(offset_frames));
}

TrainingSampleEncoder::TrainingSampleEncoder(const FeatureLayout& layout,
                                             std::vector<int> bone_joints)
    : layout_(layout), bone_joints_(std::move(bone_joints)) {
  current_.resize(layout_.dims());
  next_.resize(layout_.dims());
  target_.resize(layout_.dims().joints);
}

bool TrainingSampleEncoder::encode(const MotionSequence& sequence, const PhaseSeries* phases,
                                   std::span<const float> style, int frame, double offset_frames,
                                   Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y) {
  const int n = sequence.num_frames();
  if (frame < 0 || frame + 1 >= n || !(offset_frames > 0.0)) return false;
  const int target = target_frame(frame, offset_frames);
  if (target >= n) return false;
  if (!character_state_at_frame(sequence, bone_joints_, phases, style, frame, &current_) ||
      !character_state_at_frame(sequence, bone_joints_, phases, style, frame + 1, &next_) ||
      !target_state_at_frame(sequence, bone_joints_, target, &target_)) {
    return false;
  }
  const double time_to_target = offset_frames / sequence.fps();
  return encode_input(layout_, current_, next_.trajectory, target_, time_to_target, x) &&
         encode_output(layout_, current_.root, next_, target_, y);
}

}  // namespace mib
