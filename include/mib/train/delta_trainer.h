// Training the learned residual interpolation (runtime/delta_model.h) with LibTorch.
//
// Every batch is drawn afresh from the training clips: a clip (in proportion to its windows), a
// gap length uniform in [min_length, max_length] and a start, giving context_frames poses, the
// gap and the key after it (core/delta_window.h encodes them). The loss is the L1 distance of the
// gap frames' global joint positions (divided by the length unit) plus that of their global
// rotation matrices' first two columns, both through forward kinematics of the decoded poses, so
// the network is taught what the benchmark's L2P and L2Q measure. AdamW with a linear warm-up and
// a cosine decay to zero over `steps`.
//
// The run is deterministic for a seed and a thread count: batch i, its dropout masks and its
// input noise are drawn from generators seeded with (seed, i), so a resumed run draws what the
// uninterrupted one would have.
// The validation loss (the same loss, over fixed windows of the validation clips) is computed
// every `validate_every` steps; the model with the lowest is the one exported (without
// validation clips, the latest). With weight averaging, both are the averaged weights'.
#ifndef MIB_TRAIN_DELTA_TRAINER_H_
#define MIB_TRAIN_DELTA_TRAINER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mib/core/clip.h"
#include "mib/runtime/delta_model.h"

namespace mib::train {

struct DeltaTrainOptions {
  // The defaults are the recipe of the shipped model (RESULTS.md section 0o): three context poses
  // read as velocities, with global positions, time warping of 0.2.
  int context_frames = 3;
  int control_points = 20;
  int min_length = 5;
  int max_length = 45;
  std::vector<int> hidden = {768, 768, 768};
  long long steps = 9000;
  int batch = 256;
  double learning_rate = 1e-3;
  long long warmup_steps = 500;
  double weight_decay = 1e-4;
  int validation_windows = 2048;
  long long validate_every = 500;
  // > 0: each window's loss is taken over at most this many of its gap frames, drawn at random
  // (long gaps cost no more than short ones); 0: over all of them.
  int scored_frames = 0;
  // Regularisation against overfitting a few performers (both off at 0, both only in training):
  // the fraction of hidden units dropped each step, and the standard deviation of Gaussian noise
  // added to the normalised inputs (context, key and length, in units of their spread).
  double dropout = 0.0;
  double input_noise = 0.0;
  // The network reads the context as the last pose and the differences of consecutive poses
  // (velocities), and the key as its difference from the last pose, each normalised on its own:
  // motion a frame apart differs by a few hundredths of the poses' spread, too little for the
  // first layer to resolve from the poses themselves. A linear change of the input, folded into
  // the exported first layer, so the model file and the runtime are unchanged.
  bool difference_inputs = true;
  // > 0: each training window plays its clip at a speed drawn log-uniformly in
  // [1 / (1 + time_warp), 1 + time_warp], the poses between frames interpolated: the same
  // performances a little faster or slower, more motion than the clips hold. Validation windows
  // are never warped.
  double time_warp = 0.2;
  // The network also reads the joints' global positions (DeltaWindowShape::global_positions).
  bool global_positions = true;
  // > 0: validation and the exported model use an exponential moving average of the weights
  // with this decay per step (e.g. 0.999, about the last thousand steps), a smoother network
  // than any one step's. The decay is min(weight_average, (1 + step) / (10 + step)), so early
  // steps do not weigh the initial weights for long. 0: the weights as trained.
  double weight_average = 0.0;
  // The weight of the rotation term of the loss against the position term's 1. L2P gains from
  // less (RESULTS.md section 0q: 0.25 took L2P at 30 frames 1.9 % lower, L2Q 1.2 % higher) and
  // L2Q hardly from more.
  double rotation_weight = 1.0;
  std::uint64_t seed = 12345;
  int threads = 2;

  // Empty when every field is in range, else the first that is not.
  std::string validate() const;
};

struct DeltaStepReport {
  long long step = 0;          // steps done
  double loss = 0.0;           // running mean of the training loss since the last validation
  double learning_rate = 0.0;  // of the last step
  bool validated = false;      // a validation step (every validate_every steps, and the last)
  // On validation steps the validation loss (NaN without validation windows); NaN otherwise.
  double validation_loss = 0.0;
  // The network is now the best one: the lowest validation loss so far, or without validation
  // windows the latest.
  bool best = false;
};

class DeltaTrainer {
 public:
  // Throws mib::Error when the options are invalid, the clips do not share one skeleton or none
  // is long enough for a window.
  DeltaTrainer(const DeltaTrainOptions& options, std::vector<Clip> train,
               std::vector<Clip> validation);
  DeltaTrainer(DeltaTrainer&&) noexcept;
  ~DeltaTrainer();

  const DeltaTrainOptions& options() const;
  long long steps_done() const;
  bool finished() const { return steps_done() >= options().steps; }
  long long parameter_count() const;
  double best_validation_loss() const;  // NaN before the first validation
  // The loss over the validation windows now (NaN without any); before any step, the
  // interpolation's (the untrained network corrects nothing).
  double validation_loss();

  // Trains until `options.steps` or until `after_step` returns false. `after_step` runs after
  // every step with the trainer consistent (a checkpoint may be saved from it). Throws mib::Error
  // when the loss stops being finite.
  void train(const std::function<bool(const DeltaStepReport&)>& after_step);

  // The network as it is now (its averaged weights with weight averaging), and the best one
  // validated so far (the current one before any validation), as runtime models with the run's
  // settings in their metadata.
  DeltaModel current_model() const;
  DeltaModel best_model() const;

  // Atomically (a temporary file, then a rename). resume() throws mib::Error for a file that is
  // not a checkpoint of this trainer or was made with other options or other data.
  void save_checkpoint(const std::string& path) const;
  void resume(const std::string& path);

  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace mib::train

#endif  // MIB_TRAIN_DELTA_TRAINER_H_
