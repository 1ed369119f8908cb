// Which samples an epoch visits, and in what order, for both trainings: the first `count` of a
// permutation of `total` items drawn from a generator that depends only on (seed, epoch), so a
// resumed run draws the same ones. Torch-free.
#ifndef MIB_SRC_TRAIN_EPOCH_ORDER_H_
#define MIB_SRC_TRAIN_EPOCH_ORDER_H_

#include <cstdint>
#include <vector>

namespace mib::train {

// Indices in [0, total), `count` (<= total) of them, distinct. A partial Fisher-Yates shuffle with
// a plain modulo keeps the draw the same on every standard library (std::shuffle and the
// distributions are implementation-defined); its bias is below 1e-12 for any realistic data size.
std::vector<long long> epoch_order(long long total, long long count, std::uint64_t seed, int epoch);

// A seed for (seed, a, b) that differs for every pair (splitmix64 of the mixed values).
std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t a, std::uint64_t b = 0);

// A hash's top 53 bits as a double uniform in [0, 1).
inline double unit_interval(std::uint64_t hash) {
  return static_cast<double>(hash >> 11) * 0x1.0p-53;
}

}  // namespace mib::train

#endif  // MIB_SRC_TRAIN_EPOCH_ORDER_H_
