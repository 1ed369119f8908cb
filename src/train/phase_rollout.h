// Phase rollout (MoeConfig::phase_rollout): training rows whose phase keys are the ones the
// runtime would have reached by stepping the network itself over the frames before them, instead
// of the autoencoder's. Scheduled sampling of the phases alone: the poses stay the data's
// (teacher-forced). Each rolled row draws how many frames back its rollout starts; from there
// the now and future keys (6..12) are the network's, and so are the past keys that lie within
// the rollout (the "now" of an earlier step), while older past keys stay the data's. Torch-free:
// the trainer runs the network, these functions keep the books.
#ifndef MIB_SRC_TRAIN_PHASE_ROLLOUT_H_
#define MIB_SRC_TRAIN_PHASE_ROLLOUT_H_

#include <cstdint>
#include <span>
#include <vector>

#include "mib/core/feature_layout.h"
#include "mib/core/output_decoder.h"
#include "mib/core/phase_series.h"
#include "mib/offline/dataset_file.h"

namespace mib::train {

// The longest rollout MoeConfig::phase_rollout_steps allows (4 s at 30 fps).
inline constexpr int kMaxPhaseRolloutSteps = 120;

// Which frame of its sequence (clip or mirror) each dataset row is: row first_sample + f is the
// pair (f, f + 1) (dataset_builder.h).
class SequenceFrames {
 public:
  explicit SequenceFrames(const std::vector<DatasetSequence>& sequences);
  // -1 for a row outside every sequence.
  int frame(long long row) const;

 private:
  std::vector<long long> first_;  // sorted
  std::vector<long long> count_;
};

// A row of the batch to roll out, and over how many frames.
struct RolloutRow {
  int position = 0;  // in the batch
  int steps = 1;
};

// About `share` of the batch rows `ids`, drawn from (seed, epoch, batch, position) alone (so a
// resumed run rolls the same rows), each with steps drawn uniformly from 1..max_steps and cut to
// the frames before it in its sequence; rows at a sequence's first frame are never rolled.
std::vector<RolloutRow> phase_rollout_rows(double share, int max_steps, std::uint64_t seed,
                                           int epoch, long long batch,
                                           std::span<const long long> ids,
                                           const SequenceFrames& frames);

// The rollout's state of one row.
class RolledPhases {
 public:
  // `samples_per_key`: frames between feature keys (round(fps / 6), as the control series).
  RolledPhases(const FeatureLayout& layout, int samples_per_key);

  // Starts from the phases of the raw input row the rollout begins at (key-major, then channel,
  // then the (a sin 2 pi p, a cos 2 pi p) pair); frequencies are 0 (the input does not hold them,
  // and a step advances by the predicted frequency).
  void begin(const float* x);
  // Writes the rolled keys into a raw input row: keys 6..12, and every past key whose frame lies
  // within the steps taken (the now key of that many steps ago). Other columns are left alone.
  void write(float* x) const;
  // One runtime step, from the network's raw output `y` for the input last written.
  void step(const float* y, double dt);

  int steps_taken() const {
    return channels_ > 0 ? static_cast<int>(now_history_.size()) / channels_ - 1 : 0;
  }
  // Keys 6..12 x P, [(key - 6) * P + channel].
  const std::vector<PhaseSample>& keys() const { return keys_; }

 private:
  const FeatureLayout* layout_;
  int channels_;
  int samples_per_key_;
  std::vector<PhaseSample> keys_;
  std::vector<PhaseUpdate> updates_;      // scratch for decoding an output
  std::vector<PhaseSample> now_history_;  // key 6 at the input of each step, P per step
};

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_PHASE_ROLLOUT_H_
