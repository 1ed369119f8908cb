// The training set of a Periodic Autoencoder: every frame of every clip is the centre of one
// window, numbered consecutively clip after clip.
//
// The dataset only indexes; windows are cut from the clips' curves when a batch is filled, so a
// few hundred thousand windows cost the curves' memory (frames x 3J floats), not T times that.
// It does not own the clips: they must outlive it.
#ifndef MIB_TRAIN_PAE_DATASET_H_
#define MIB_TRAIN_PAE_DATASET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "mib/train/pae_input.h"

namespace mib::train {

class PaeDataset {
 public:
  // Uses the clips with at least `min_frames` frames (shorter ones teach the network the clamped
  // ends more than motion); `window_samples` is T. Throws mib::Error when clips disagree on the
  // joint count.
  PaeDataset(const std::vector<PaeClip>& clips, int window_samples, int min_frames = 1);

  int num_clips() const { return static_cast<int>(clips_.size()); }  // clips used
  int num_skipped() const { return skipped_; }                       // clips too short
  long long num_windows() const { return offsets_.back(); }
  int num_joints() const { return num_joints_; }
  int window_samples() const { return samples_; }
  // Floats per window: 3J * T.
  long long window_size() const { return 3LL * num_joints_ * samples_; }

  // Fills out[i * window_size() ...] with window indices[i], for i < count.
  void fill(const long long* indices, int count, float* out) const;

  // Identifies the data (file names, mirroring, frame counts, joints, T), so that a resumed
  // training can check it continues on the same windows.
  std::string fingerprint() const;

 private:
  std::vector<const PaeClip*> clips_;
  std::vector<long long> offsets_{0};  // first window of each clip, then the total
  int samples_ = 0;
  int num_joints_ = 0;
  int skipped_ = 0;
};

}  // namespace mib::train

#endif  // MIB_TRAIN_PAE_DATASET_H_
