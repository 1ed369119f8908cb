// Options of a Periodic Autoencoder (DeepPhase) training run: the network's shape, the input
// filtering, the optimiser and its schedule, and how many windows an epoch visits.
//
// The defaults follow the reference configuration (5 channels, a 2 s window, a 3.25 Hz low-pass,
// batch 32, AdamW at 1e-4 with cosine warm restarts after epochs 10, 30, 70, ..., 10 epochs, seed
// 23456), except that an epoch visits a random subset of at most 50,000 windows, so that a full
// training on the Bandai Namco or LaFAN1 training split fits in well under an hour on two CPU
// cores. Every option is recorded in the checkpoint, so a model file says how it was made.
#ifndef MIB_TRAIN_PAE_OPTIONS_H_
#define MIB_TRAIN_PAE_OPTIONS_H_

#include <cstdint>
#include <string>

namespace mib::train {

struct PaeOptions {
  int channels = 5;             // phase channels P, >= 1
  double window_s = 2.0;        // seconds of motion each window spans, centred on its frame, > 0
  double cutoff_hz = 3.25;      // low-pass of the velocity curves (Hz); 0 = no filtering
  int epochs = 10;              // total epochs of the run, >= 1
  int batch_size = 32;          // windows per optimiser step, >= 2 (batch norm needs two)
  double learning_rate = 1e-4;  // peak of the cosine schedule, > 0
  double min_learning_rate = 1e-7;  // trough of the cosine schedule, in [0, learning_rate]
  double weight_decay = 1e-4;       // decoupled decay, scaled by the schedule, >= 0
  int restart_period = 10;          // epochs of the first cosine cycle, >= 1
  int restart_multiplier = 2;       // each cycle is this many times longer than the last, >= 1
  // Windows per epoch: a fresh random subset each epoch; 0 = every window of the data.
  long long max_windows_per_epoch = 50'000;
  std::uint64_t seed = 23456;  // weight initialisation and the per-epoch shuffles
};

// The defaults above, for callers that want to say so.
PaeOptions default_options();

// Empty if every field is in range, else a message naming the first bad field.
std::string validate_options(const PaeOptions& options);

// Samples per window: window_s * fps rounded to an even number, plus one, so the window has a
// centre sample (61 for 2 s at 30 Hz, 121 at 60 Hz).
int window_samples(double window_s, double fps);

// The options as a JSON object (every field; `indent` < 0 writes one line), and back. Parsing
// starts from the defaults, so a checkpoint written before an option existed still loads; it throws
// mib::Error naming `source` for malformed text or a value out of range.
std::string format_options_json(const PaeOptions& options, int indent = 2);
PaeOptions parse_options_json(const std::string& text, const std::string& source);

}  // namespace mib::train

#endif  // MIB_TRAIN_PAE_OPTIONS_H_
