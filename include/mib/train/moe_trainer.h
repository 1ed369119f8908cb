// Training the phase-gated mixture-of-experts in-betweening network (reference-system.md
// section 5) on a dataset file, with checkpoints that resume exactly and export to the runtime
// model (mib/runtime/model.h).
//
// The data: the rows of a .mibdata file (memory-mapped, owned by the caller's DatasetReader, which
// must outlive the trainer). Whole sequences, a clip and its mirror together, are held out for the
// validation loss, chosen from the seed. Each epoch visits a random subset of the remaining samples
// (all of them when max_samples_per_epoch is 0) in a random order drawn from (seed, epoch) alone;
// dropout masks come from (seed, epoch, batch); the weights from the seed. A checkpoint holds the
// weights, the optimiser's moments and step count, the position (epoch, batch) and the running
// loss of the epoch, so a run stopped after any batch and resumed gives the same losses and
// weights as an uninterrupted one (bit for bit with one thread).
//
// Loss: MSE between the network's normalised prediction and the normalised target. Optimiser: the
// reference's AdamW with decoupled weight decay and cosine warm restarts (mib/train/schedule.h),
// stepped once per batch.
#ifndef MIB_TRAIN_MOE_TRAINER_H_
#define MIB_TRAIN_MOE_TRAINER_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mib/offline/dataset_file.h"
#include "mib/runtime/model.h"
#include "mib/train/moe_config.h"

namespace mib::train {

struct MoeBatchProgress {
  int epoch = 0;               // 0-based
  long long batch = 0;         // batches done in this epoch
  long long batches = 0;       // in this epoch
  long long samples_done = 0;  // in this epoch
  long long samples_in_epoch = 0;
  double loss = 0.0;           // running mean over this epoch's samples so far
  double learning_rate = 0.0;  // of the last batch
};

struct MoeEpochReport {
  int epoch = 0;  // 0-based
  long long samples = 0;
  double train_loss = 0.0;       // mean over the epoch's samples (with dropout)
  double validation_loss = 0.0;  // eval mode; NaN without validation samples
  // The held-out take (source file) with the largest share of the validation loss, and that share
  // in [0, 1]: a take unlike anything left for training (the only dance of a data set) can hold
  // nearly all of it and hide how the others go. Empty and 0 without validation samples; not kept
  // in checkpoints (a resumed run's history has them empty).
  std::string validation_worst_take;
  double validation_worst_share = 0.0;
  double seconds = 0.0;        // training time of the epoch, across resumes
  double learning_rate = 0.0;  // at its last batch
};

class MoeTrainer {
 public:
  // A fresh run. Throws mib::Error for an invalid config or one that does not fit the data
  // (phases "on" without phases, too few samples).
  MoeTrainer(const MoeConfig& config, const DatasetReader& data, const std::string& dataset_path);
  // Continues the run saved in `checkpoint`. Throws mib::Error when it is not a checkpoint of this
  // trainer or was made from other data.
  static MoeTrainer resume(const std::string& checkpoint, const DatasetReader& data,
                           const std::string& dataset_path);
  // The config recorded in a checkpoint, without loading the weights.
  static MoeConfig checkpoint_config(const std::string& checkpoint);

  MoeTrainer(MoeTrainer&&) noexcept;
  MoeTrainer& operator=(MoeTrainer&&) noexcept;
  ~MoeTrainer();

  const MoeConfig& config() const;
  // Changes what does not alter the run's results: the total epochs and the threads.
  void set_epochs(int epochs);
  void set_threads(int threads);
  // Fine-tuning a resumed run with another phase dropout (recorded in the config and the log).
  void set_phase_dropout(double share);
  void set_precision(const std::string& precision);  // of export; throws for an unknown name

  // The character (profile JSON, skeleton BVH text) for export when the dataset header does not
  // record it; saved in the checkpoint. The header's own always wins.
  void set_character(const std::string& profile_json, const std::string& skeleton_bvh);
  bool has_character() const;  // export can describe the character

  bool gated() const;  // phase-gated experts (false: the plain network)
  int epochs_done() const;
  bool finished() const { return epochs_done() >= config().epochs; }
  long long batches_done_in_epoch() const;  // > 0 after a checkpoint inside an epoch
  long long training_samples() const;       // samples outside the held-out sequences
  long long validation_samples() const;     // held-out samples the validation loss uses
  long long samples_per_epoch() const;
  long long batches_per_epoch() const;
  long long parameter_count() const;
  const std::vector<MoeEpochReport>& history() const;

  // Trains the rest of the current epoch, then computes the validation loss. `after_batch` is
  // called after every batch with the trainer in a consistent state (save_checkpoint may be called
  // from it); returning false stops the epoch there, and train_epoch returns nullopt. Throws
  // mib::Error when the loss stops being finite.
  std::optional<MoeEpochReport> train_epoch(
      const std::function<bool(const MoeBatchProgress&)>& after_batch = {});
  // Mean normalised MSE over the validation samples in eval mode; NaN when there are none.
  double validation_loss() const;
  // The same loss, and each held-out take's share of it.
  struct ValidationBreakdown {
    double loss = 0.0;                                        // validation_loss()
    std::vector<std::pair<std::string, double>> take_shares;  // (source, share), largest first
  };
  ValidationBreakdown validation_breakdown() const;
  // The held-out takes (dataset source names), in the dataset's order.
  std::vector<std::string> validation_takes() const;

  // Writes the checkpoint atomically (a temporary file, then a rename).
  void save_checkpoint(const std::string& path) const;
  // The trained network as a runtime model (weights at float32; `precision` set from the config),
  // with the character from the dataset header and the run's metadata. Throws mib::Error when the
  // dataset has no skeleton or profile (files made before they were recorded).
  RuntimeModel runtime_model() const;
  std::string metadata_json() const;

  // Raw outputs for `count` raw inputs (row-major), in eval mode (no dropout): the network's, as
  // MoeNetwork computes them; with posture_residual the posture block is the change, to which the
  // runtime adds the input's posture (posture_residual.h).
  std::vector<float> predict(const float* x, int count) const;
  // Every parameter, flattened in a fixed order (for comparing runs).
  std::vector<float> parameters() const;

  struct State;

 private:
  explicit MoeTrainer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace mib::train

#endif  // MIB_TRAIN_MOE_TRAINER_H_
