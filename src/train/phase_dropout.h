// Phase dropout (MoeConfig::phase_dropout): training rows whose phase input is zeroed, as the
// runtime's phases are before it has bootstrapped them. Torch-free.
#ifndef MIB_SRC_TRAIN_PHASE_DROPOUT_H_
#define MIB_SRC_TRAIN_PHASE_DROPOUT_H_

#include <cstdint>

namespace mib::train {

// Zeroes columns [begin, end) of a `share` of the n rows of x (row-major, `input_size` columns).
// Which rows depends only on (seed, epoch, batch, row), so a resumed run drops the same ones.
// Returns the number of rows dropped.
int drop_phase_rows(double share, std::uint64_t seed, int epoch, long long batch, int n,
                    int input_size, int begin, int end, float* x);

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_PHASE_DROPOUT_H_
