// Reading the network output Y back into world space: the exact inverse of encode_output
// (output_encoder.h) for every block, given the frames the blocks are expressed in.
//
// The runtime decodes the ego-centric blocks with the current (root) or the new root and the
// goal-centric ones with the target, then blends them (reference section 6.2 D); the blending is
// the runtime's, these functions only undo the encoding. Directions are decoded from their xz
// components (y = 0); bone forward and up vectors are normalised, root directions become yaw
// rotations. Nothing allocates: results go into caller-owned spans.
#ifndef MIB_CORE_OUTPUT_DECODER_H_
#define MIB_CORE_OUTPUT_DECODER_H_

#include <Eigen/Core>
#include <span>

#include "mib/core/character_state.h"
#include "mib/core/feature_layout.h"
#include "mib/core/phase_series.h"

namespace mib {

struct RootPrediction {
  RootTransform root;
  Vec3 velocity = Vec3::Zero();
};

// Block `root` (in `current_root`'s frame) or `goal_root` (in `target_root`'s frame). False if
// `y` does not have the layout's size or the block is absent.
bool decode_root(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                 const RootTransform& current_root, RootPrediction* out);
bool decode_goal_root(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                      const RootTransform& target_root, RootPrediction* out);

// Future keys 7..12 (6 keys): `trajectory` in the frame of `next_root`, `goal_trajectory` in
// the target root's.
bool decode_trajectory(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                       const RootTransform& next_root, std::span<TrajectoryKey> keys);
bool decode_goal_trajectory(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                            const RootTransform& target_root, std::span<TrajectoryKey> keys);

// Predicted styles of keys 6..12 (7 * S values, [key - 6][s]): the root style, then the future
// keys' styles.
bool decode_key_styles(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                       std::span<float> styles);

// The next bones (J): `posture` in the frame of `next_root`, `goal_posture` in target joint
// space of `target`.
bool decode_posture(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                    const RootTransform& next_root, std::span<BoneState> bones);
bool decode_goal_posture(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                         const TargetState& target, std::span<BoneState> bones);

// The C contact values as predicted (the runtime clamps and smooths them).
bool decode_contacts(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                     std::span<float> contacts);

// The phase update of keys 6..12 (7 * P entries, [(key - 6) * P + channel]).
struct PhaseUpdate {
  float x = 0.0f;  // a sin 2 pi p
  float y = 0.0f;  // a cos 2 pi p
  float amplitude = 0.0f;
  float frequency = 0.0f;
};
bool decode_phase_update(const FeatureLayout& layout, Eigen::Ref<const Eigen::VectorXf> y,
                         std::span<PhaseUpdate> updates);

// The runtime's phase step for one key sample (reference-system.md section 6.2): the phase
// advances by the predicted frequency over `dt` seconds and is then pulled toward the predicted
// phase (`pull` 0: not at all, 0.5: the angular midpoint, 1: the prediction); amplitude and
// frequency become the predicted ones. The one rule the controller and the trainer's phase
// rollout (MoeConfig::phase_rollout) both follow.
void apply_phase_update(const PhaseUpdate& update, double dt, float pull, PhaseSample* phase);
// The pull of the controller's every step (its warm-up has its own, ControllerOptions).
inline constexpr float kPhaseStepPull = 0.5f;

}  // namespace mib

#endif  // MIB_CORE_OUTPUT_DECODER_H_
