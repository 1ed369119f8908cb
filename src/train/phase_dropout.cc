#include "phase_dropout.h"

#include <algorithm>
#include <cstddef>

#include "epoch_order.h"

namespace mib::train {

int drop_phase_rows(double share, std::uint64_t seed, int epoch, long long batch, int n,
                    int input_size, int begin, int end, float* x) {
  if (!(share > 0.0) || end <= begin) return 0;
  int dropped = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t h =
        mix_seed(seed, (static_cast<std::uint64_t>(epoch) << 32) + 7,
                 static_cast<std::uint64_t>(batch) * 65536u + static_cast<std::uint64_t>(i));
    if (unit_interval(h) >= share) continue;
    float* row = x + static_cast<std::size_t>(i) * static_cast<std::size_t>(input_size);
    std::fill(row + begin, row + end, 0.0f);
    ++dropped;
  }
  return dropped;
}

}  // namespace mib::train
