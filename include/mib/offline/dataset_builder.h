// Building a dataset file (dataset_file.h) from motion clips: the training pairs of every clip
// and its mirror, one clip at a time, so memory stays bounded whatever the dataset's size.
//
// For each clip, and then its mirror: the MotionSequence at the profile's rate, its phase file
// ("<stem>.phases" / "<stem>.mirror.phases" in the phase folder) when phases are used, and one
// sample per pair of consecutive frames (f, f + 1), f = 0 .. n - 2, encoded by
// TrainingSampleEncoder (training_sample.h). The target offset is drawn per sample, uniformly
// (continuous) from [offset_min, min(offset_max, n - 1 - f)] frames: near the clip's end the
// range shrinks so that the target is always a real frame of the clip, never a reflected or
// clamped one whose time feature would lie ("shrink-to-clip"); where fewer than offset_min frames
// are left, the offset is the frames left. Every sequence draws from its own generator, seeded
// from the seed, the clip's file name and the mirror flag, so a clip's samples do not depend on
// which other clips are in the build, and the same inputs give a byte-identical file.
#ifndef MIB_OFFLINE_DATASET_BUILDER_H_
#define MIB_OFFLINE_DATASET_BUILDER_H_

#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "mib/core/feature_layout.h"
#include "mib/core/profile.h"

namespace mib {

inline constexpr const char* kOffsetPolicy = "shrink-to-clip";

struct DatasetBuildOptions {
  SkeletonProfile profile;
  std::vector<std::string> clips;    // BVH files, in the order their samples are written
  // Clips whose datasets define the label vocabulary (the style one-hot), read before `clips`:
  // give every clip of the data folders so that train and test builds agree. Empty: `clips`.
  std::vector<std::string> vocabulary_clips;
  std::string split = "all";         // recorded in the header
  std::string phases_dir;            // empty: no phases (P = 0)
  bool skip_missing_phases = false;  // skip clips without phase files instead of failing
  bool mirror = true;
  bool styles = false;  // one-hot style labels (needs label files, see clip_labels.h)
  bool goal_outputs = true;
  double offset_min = 1.0;  // frames
  double offset_max = 60.0;
  // The share of samples whose target pose velocities are given as zero, so that a model also
  // learns to reach keyframes whose velocities are unknown (a user's pose, the LaFAN1
  // benchmark's target frame). Drawn per sample from the seed, independently of the offsets.
  double target_velocity_dropout = 0.0;
  uint64_t seed = 1;
};

struct DatasetBuildProgress {
  int clips_done = 0;
  int clips_total = 0;
  long long samples = 0;
  std::string clip;  // the clip just finished
};

struct DatasetBuildResult {
  long long samples = 0;
  FeatureDims dims;
  int input_size = 0;
  int output_size = 0;
  int clips = 0;                     // clips with samples
  int sequences = 0;                 // clips x mirror
  std::vector<std::string> skipped;  // "CLIP: why"
};

// Writes the dataset to `out_path` (atomically). Throws Error naming the clip or file for bad
// input: an unreadable clip, a skeleton that does not fit the profile or differs from the first
// clip's, a missing or mismatched phase file, a clip without labels under `styles`, or no samples
// at all.
DatasetBuildResult build_dataset(
    const DatasetBuildOptions& options, const std::string& out_path,
    const std::function<void(const DatasetBuildProgress&)>& progress = {});

// The target offset, in frames, for a uniform draw u in [0, 1) at `frame` of a clip of
// `num_frames` frames (the policy above).
double target_offset_frames(double u, int frame, int num_frames, double offset_min,
                            double offset_max);

// The generator seed of one sequence.
uint64_t sequence_seed(uint64_t seed, const std::string& clip_path, bool mirrored);

// The target offsets of one sequence, frame after frame, as build_dataset draws them.
class TargetOffsetSampler {
 public:
  TargetOffsetSampler(uint64_t seed, const std::string& clip_path, bool mirrored, double offset_min,
                      double offset_max);
  // The offset (frames) for the sample at `frame`; call once per frame, in order.
  double next(int frame, int num_frames);

 private:
  std::mt19937_64 rng_;
  double offset_min_;
  double offset_max_;
};

}  // namespace mib

#endif  // MIB_OFFLINE_DATASET_BUILDER_H_
