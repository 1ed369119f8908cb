// Phase jitter (MoeConfig::phase_jitter): training rows whose phase input is turned and scaled,
// channel by channel, as the phases the runtime bootstraps from a few context frames are off from
// the autoencoder's. Torch-free.
#ifndef MIB_SRC_TRAIN_PHASE_JITTER_H_
#define MIB_SRC_TRAIN_PHASE_JITTER_H_

#include <cstdint>

namespace mib::train {

struct PhaseJitter {
  double share = 0.0;      // of the rows jittered, in [0, 1]
  double max_turn = 0.0;   // each channel's phase moves by up to this many cycles either way
  double max_scale = 0.0;  // each channel's amplitude is multiplied by a factor in 1 +- this
};

// The phase block [begin, begin + keys * channels * 2) of x (row-major, `input_size` columns) is
// key-major, then channel, then the (a sin 2 pi p, a cos 2 pi p) pair (mib/core/feature_layout.h).
// A jittered row gets, per channel, one turn and one amplitude factor for all its keys, so the
// keys stay a consistent phase history that is merely off. Which rows and by how much depends
// only on (seed, epoch, batch, row), so a resumed run jitters the same. Returns the rows jittered.
int jitter_phase_rows(const PhaseJitter& jitter, std::uint64_t seed, int epoch, long long batch,
                      int n, int input_size, int begin, int keys, int channels, float* x);

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_PHASE_JITTER_H_
