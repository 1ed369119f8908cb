// The layout of the in-betweening network's input vector X and output vector Y: named blocks with
// offsets and sizes computed from the character (J bones, C contact sensors), the phase channel
// count P (0 = no phases), the style count S (0 = no style labels) and whether the goal-frame
// (bi-directional) outputs are present.
//
// The blocks, in order (J = 22, C = 5, P = 5, S = 0 gives the reference's 784 / 757 dimensions):
//
//   X  trajectory  keys 0..12: pos.xz, dir.xz, vel.xz, time to target, [S styles]   target root
//      posture     bones: pos, fwd, up, vel (3 each)                                 current root
//      target      target pose bones: pos, fwd, up, vel                              current root
//      contacts    keys 0..6: C values                                               -
//      phases      keys 0..12: per channel (a sin 2 pi p, a cos 2 pi p)              -
//
//   Y  root             next root: pos.xz, dir.xz, vel.xz                            current root
//      goal_root        next root: pos.xz, dir.xz, vel.xz                            target root
//      root_style       next root's S styles
//      trajectory       keys 7..12 of the next frame: pos.xz, dir.xz, vel.xz         next root
//      goal_trajectory  keys 7..12: pos.xz, dir.xz, vel.xz, [S styles]               target root
//      posture          next pose bones: pos, fwd, up, vel                           next root
//      goal_posture     next pose bones: pos, fwd, up, vel        target joint space (see below)
//      contacts         C values of the next frame
//      phase_update     keys 6..12 of the next frame: per channel (a sin, a cos, a, f)
//
// "Target joint space" for bone j is the frame at the target pose's bone j position with the
// target root's rotation. Without goal outputs the goal_* blocks are absent (size 0) and the
// future keys' styles move to the `trajectory` block, so every style value is still predicted
// exactly once per key. Keys are at (k - 6) / 6 s (character_root.h); key 6 is "now".
//
// Within a block, items (keys or bones) are contiguous and each item's values are in the order
// listed; phase blocks are key-major, then channel, then component. Labels name every dimension,
// e.g. "traj[3].pos.x", "posture[LeftFoot].fwd.z", "phase[12][4].y", so a dataset file or a model
// describes itself.
#ifndef MIB_CORE_FEATURE_LAYOUT_H_
#define MIB_CORE_FEATURE_LAYOUT_H_

#include <array>
#include <string>
#include <vector>

namespace mib {

struct FeatureDims {
  int joints = 0;            // J: bones of the posture blocks
  int contacts = 0;          // C: contact sensors
  int phase_channels = 0;    // P: 0 = no phase inputs and no phase updates
  int styles = 0;            // S: 0 = no style labels
  bool goal_outputs = true;  // the goal-frame root, trajectory and posture outputs

  bool operator==(const FeatureDims&) const = default;
};

// Counts fixed by the method.
inline constexpr int kFeatureKeys = 13;         // trajectory and phase keys 0..12
inline constexpr int kContactKeys = 7;          // input contacts: keys 0..6 (past and now)
inline constexpr int kFirstFutureKey = 7;       // output trajectory: keys 7..12,
inline constexpr int kFutureKeys = 6;           //   6 of them
inline constexpr int kFirstPhaseUpdateKey = 6;  // output phases: keys 6..12,
inline constexpr int kPhaseUpdateKeys = 7;      //   7 of them
inline constexpr int kRootValues = 6;           // pos.xz, dir.xz, vel.xz
inline constexpr int kBoneValues = 12;          // pos, fwd, up, vel (xyz each)

enum class InputBlock { kTrajectory, kPosture, kTarget, kContacts, kPhases };
inline constexpr int kInputBlockCount = 5;

enum class OutputBlock {
  kRoot,
  kGoalRoot,
  kRootStyle,
  kTrajectory,
  kGoalTrajectory,
  kPosture,
  kGoalPosture,
  kContacts,
  kPhaseUpdate,
};
inline constexpr int kOutputBlockCount = 9;

// One block of a feature vector. Absent blocks keep their name and have size 0 (their offset is
// where they would start).
struct FeatureBlock {
  const char* name = "";
  int offset = 0;
  int items = 0;      // keys, bones, or 1
  int item_size = 0;  // values per item
  int size() const { return items * item_size; }
  int end() const { return offset + size(); }
  bool present() const { return size() > 0; }
};

class FeatureLayout {
 public:
  FeatureLayout() : FeatureLayout(FeatureDims{}) {}
  // Dimensions must be >= 0 (negative values are treated as 0).
  explicit FeatureLayout(const FeatureDims& dims);

  const FeatureDims& dims() const { return dims_; }
  int input_size() const { return input_size_; }
  int output_size() const { return output_size_; }

  const FeatureBlock& block(InputBlock b) const { return input_[static_cast<int>(b)]; }
  const FeatureBlock& block(OutputBlock b) const { return output_[static_cast<int>(b)]; }
  const std::array<FeatureBlock, kInputBlockCount>& input_blocks() const { return input_; }
  const std::array<FeatureBlock, kOutputBlockCount>& output_blocks() const { return output_; }

  // The output trajectory block whose keys carry the S style values (after their 6 root values):
  // goal_trajectory with goal outputs, trajectory without.
  OutputBlock key_style_block() const {
    return dims_.goal_outputs ? OutputBlock::kGoalTrajectory : OutputBlock::kTrajectory;
  }

  bool operator==(const FeatureLayout& other) const { return dims_ == other.dims_; }

 private:
  FeatureDims dims_;
  std::array<FeatureBlock, kInputBlockCount> input_;
  std::array<FeatureBlock, kOutputBlockCount> output_;
  int input_size_ = 0;
  int output_size_ = 0;
};

// Names used in labels. A list of the wrong length (e.g. empty) falls back to indices, so labels
// always exist: "posture[3].pos.x", "contacts[6][2]", "style[1]".
struct FeatureNames {
  std::vector<std::string> bones;     // J
  std::vector<std::string> contacts;  // C
  std::vector<std::string> styles;    // S
};

// One label per dimension of X (input_size()) and of Y (output_size()).
std::vector<std::string> input_labels(const FeatureLayout& layout, const FeatureNames& names);
std::vector<std::string> output_labels(const FeatureLayout& layout, const FeatureNames& names);

}  // namespace mib

#endif  // MIB_CORE_FEATURE_LAYOUT_H_
