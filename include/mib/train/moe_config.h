// Options of an in-betweening network training run (`mib train`, docs/training.md): the network's
// shape, the optimiser and its schedule, the validation split, and how much of the data an epoch
// visits.
//
// The defaults follow the reference (reference-system.md sections 5.1-5.3: 8 experts, 512 hidden,
// gating 128, dropout 0.3, AdamW 1e-4 / 1e-4 with cosine warm restarts after epochs 10, 30, 70,
// 150 epochs, seed 23456) except the batch size: 256 instead of 32, because on two CPU cores a
// batch of 32 leaves the matrix products too small to keep the cores busy (about 2,000 samples/s
// against 3,500+ at 256; docs/training.md has the measurements). The schedule's weight decay scales
// with sqrt(B / N) as in the reference. The network's input and output follow the dataset's layout
// (goal outputs, styles and phases are properties of the dataset). Every option is recorded in the
// checkpoint and the model's metadata.
#ifndef MIB_TRAIN_MOE_CONFIG_H_
#define MIB_TRAIN_MOE_CONFIG_H_

#include <cstdint>
#include <string>

namespace mib::train {

struct MoeConfig {
  int experts = 8;          // E >= 2 with phases; the plain network has 1
  int hidden = 512;         // main network hidden units
  int gating_hidden = 128;  // gating network hidden units
  double dropout = 0.3;     // on the input of every layer of both networks, in [0, 1)
  // "auto": phase-gated experts when the dataset has phases (P > 0), else the plain network;
  // "on": phase-gated experts (error without phases); "none": the plain network (1 expert, no
  // gating; the phases are not read) even if the dataset has them, for the ablation.
  std::string phases = "auto";
  // Share of training samples whose phase input is zeroed (amplitude 0 everywhere, what the
  // runtime has before it knows any phase), so the network also learns to predict the motion and
  // its phases from the motion alone. Without it, phases bootstrapped at run time (from the context
  // frames) meet a network that only ever saw the autoencoder's phases. Validation never drops.
  double phase_dropout = 0.0;
  // Share of training samples whose phase input is jittered (src/train/phase_jitter.h): per
  // channel, all 13 keys turned by one random amount (up to phase_jitter_turn of a cycle either
  // way) and scaled by one random factor (within 1 +- phase_jitter_scale). Phases bootstrapped
  // at run time from a few context frames are off from the autoencoder's in just these ways; the
  // targets (the next frame's phases) stay the autoencoder's, so the network learns to pull such
  // phases back to the motion's. Validation never jitters.
  double phase_jitter = 0.0;
  double phase_jitter_turn = 0.1;
  double phase_jitter_scale = 0.4;
  // Share of training samples whose phases are rolled out (src/train/phase_rollout.h): the
  // network, in eval mode and without gradients, steps from the autoencoder's phases of a frame
  // 1..phase_rollout_steps (at most 120, drawn per sample) before, on the data's poses, updating
  // the phases as the runtime does, and the sample is trained on the phases it reached (keys
  // 6..12 and the past keys within the rollout). Scheduled sampling of the phases: at run time the
  // network reads the phases it predicted itself. Jitter and dropout apply after it. Validation
  // never rolls out.
  double phase_rollout = 0.0;
  int phase_rollout_steps = 4;
  // The network predicts each bone's change from the input posture to the next one rather than
  // the next posture itself (mib/core/posture_residual.h; the model records it). Off: the
  // reference's absolute prediction.
  bool posture_residual = false;
  int epochs = 150;
  int batch_size = 256;
  double learning_rate = 1e-4;      // peak of the cosine schedule
  double min_learning_rate = 1e-7;  // its trough
  double weight_decay = 1e-4;       // decoupled, scaled by the schedule
  int restart_period = 10;          // epochs of the first cosine cycle
  int restart_multiplier = 2;       // each cycle is this many times longer than the last
  // Whole sequences (a clip and its mirror together) held out for the validation loss.
  double validation_fraction = 0.05;
  long long max_validation_samples = 20'000;  // an evenly spaced subset of the held-out samples
  long long max_samples_per_epoch = 0;        // a fresh random subset each epoch; 0 = all
  int threads = 2;                            // LibTorch (and BLAS) threads
  std::uint64_t seed = 23456;                 // weights, validation split, shuffles, dropout
  double checkpoint_minutes = 5.0;    // also checkpoint inside an epoch this often; 0 = never
  std::string precision = "float32";  // of the exported weights: float32, float16, bfloat16
};

// Empty if every field is in range, else a message naming the first bad field.
std::string validate_config(const MoeConfig& config);

// The config as a JSON object (every key; `indent` < 0 writes one line), and back. Parsing starts
// from `base` (the defaults) and every key is optional; an unknown key, a wrong type or a value
// out of range throws mib::Error naming `source` and the key.
std::string format_config_json(const MoeConfig& config, int indent = 2);
MoeConfig parse_config_json(const std::string& text, const std::string& source,
                            const MoeConfig& base = {});
// Reads a config file (throws mib::Error when it cannot be read or parsed).
MoeConfig read_config(const std::string& path, const MoeConfig& base = {});

}  // namespace mib::train

#endif  // MIB_TRAIN_MOE_CONFIG_H_
