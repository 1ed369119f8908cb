// One training pair (X, Y) from a motion sequence: the current frame, the next frame and a target
// pose some time ahead, encoded with the same encoders the runtime calls.
//
// For the frame pair (f, f + 1) and a target offset of `offset_frames` (any real number > 0):
//   - the target pose and root are those of the nearest frame, round(f + offset_frames);
//   - the time feature uses the unrounded offset, offset_frames / fps seconds;
//   - X reads the current state at f, the next frame's trajectory window and the target;
//   - Y reads the next state at f + 1 relative to the current root and the target.
// Frame indices of keys come from times ((k - 6) / 6 s), so any frame rate works.
#ifndef MIB_CORE_TRAINING_SAMPLE_H_
#define MIB_CORE_TRAINING_SAMPLE_H_

#include <Eigen/Core>
#include <span>
#include <vector>

#include "mib/core/character_state.h"
#include "mib/core/feature_layout.h"
#include "mib/core/motion_sequence.h"
#include "mib/core/phase_series.h"

namespace mib {

// The frame a target `offset_frames` after `frame` uses: the nearest one.
int target_frame(int frame, double offset_frames);

// Owns the state buffers, sized once for its layout; encode() allocates nothing.
class TrainingSampleEncoder {
 public:
  // `bone_joints` are the posture bones (feature_bones), one per layout joint.
  TrainingSampleEncoder(const FeatureLayout& layout, std::vector<int> bone_joints);

  // Writes X and Y of the pair (frame, frame + 1). `phases` may be null without phase channels;
  // `style` has S values. False if the pair or the target frame lies outside the clip, or a size
  // does not match the layout.
  bool encode(const MotionSequence& sequence, const PhaseSeries* phases,
              std::span<const float> style, int frame, double offset_frames,
              Eigen::Ref<Eigen::VectorXf> x, Eigen::Ref<Eigen::VectorXf> y);

  const FeatureLayout& layout() const { return layout_; }
  // The states of the last encode() call.
  const CharacterState& current() const { return current_; }
  const CharacterState& next() const { return next_; }
  const TargetState& target() const { return target_; }

 private:
  FeatureLayout layout_;
  std::vector<int> bone_joints_;
  CharacterState current_;
  CharacterState next_;
  TargetState target_;
};

}  // namespace mib

#endif  // MIB_CORE_TRAINING_SAMPLE_H_
