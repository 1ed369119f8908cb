// Training a Periodic Autoencoder, one epoch at a time, with checkpoints that resume exactly.
//
// Each epoch visits a random subset of the dataset's windows (all of them when
// max_windows_per_epoch is 0 or exceeds the data) in a random order, both drawn from a generator
// seeded by (seed, epoch) alone; the weights are initialised from the seed. A checkpoint holds the
// weights, the batch-norm statistics, the optimiser's moments and step count, the epochs done, the
// options and a fingerprint of the data. So training N epochs, saving, resuming and training on
// gives the same weights as training without a break (bit for bit with one LibTorch thread; with
// more threads reductions may be ordered differently).
//
// Loss: mean squared error between the reconstruction and the input window. Optimiser: the
// reference's AdamW with decoupled weight decay and cosine warm restarts, implemented by hand (see
// src/train/adamw_restarts.h), stepped once per batch.
#ifndef MIB_TRAIN_PAE_TRAINER_H_
#define MIB_TRAIN_PAE_TRAINER_H_

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mib/train/pae_dataset.h"
#include "mib/train/pae_model.h"
#include "mib/train/pae_options.h"

namespace mib::train {

// LibTorch's intra-op thread count for training and extraction (it defaults to 1 on these
// machines); process-wide.
void set_torch_threads(int threads);

struct PaeBatchProgress {
  int epoch = 0;               // 0-based
  long long windows_done = 0;  // in this epoch
  long long windows_in_epoch = 0;
  double loss = 0.0;           // running mean over this epoch's batches so far
  double learning_rate = 0.0;  // of the last batch
};

struct PaeEpochReport {
  int epoch = 0;  // 0-based
  long long windows = 0;
  double loss = 0.0;           // mean over the epoch's windows
  double learning_rate = 0.0;  // at the end of the epoch
  double seconds = 0.0;
};

class PaeTrainer {
 public:
  // A fresh run for a skeleton of `num_joints` joints sampled at `fps`. `profile_json` (optional)
  // is stored in the checkpoint so extraction can rebuild the same input. Throws mib::Error for
  // invalid options.
  PaeTrainer(const PaeOptions& options, int num_joints, double fps,
             const std::string& profile_json = "");
  // Continues the run saved in `path`. Throws mib::Error when it is not a PAE checkpoint.
  static PaeTrainer resume(const std::string& path);

  PaeTrainer(PaeTrainer&&) noexcept;
  PaeTrainer& operator=(PaeTrainer&&) noexcept;
  ~PaeTrainer();

  const PaeOptions& options() const;
  int epochs_done() const;
  bool finished() const { return epochs_done() >= options().epochs; }
  // Changes the run's total epochs (to extend a finished run); the schedule does not depend on it.
  void set_epochs(int epochs);
  // The data's fingerprint (PaeDataset::fingerprint) once an epoch has run, else empty.
  const std::string& data_fingerprint() const;
  const std::vector<double>& loss_history() const;  // mean loss of each epoch done

  // Windows an epoch of `data` visits.
  long long windows_per_epoch(const PaeDataset& data) const;

  // Trains the next epoch. `progress` is called after every batch. Throws mib::Error when the data
  // do not fit the model (joints, window) or differ from the data of the epochs before (a resumed
  // run must continue on the same windows), or when the loss stops being finite.
  PaeEpochReport train_epoch(const PaeDataset& data,
                             const std::function<void(const PaeBatchProgress&)>& progress = {});

  // Writes the checkpoint atomically (a temporary file, then a rename).
  void save(const std::string& path) const;

  // The model being trained; it shares the weights, so it sees later epochs too.
  PaeModel model() const;

  // Every parameter and batch-norm statistic, flattened in a fixed order (for comparing runs).
  std::vector<float> parameters() const;

  struct State;

 private:
  explicit PaeTrainer(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace mib::train

#endif  // MIB_TRAIN_PAE_TRAINER_H_
