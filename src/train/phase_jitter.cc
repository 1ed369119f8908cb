#include "phase_jitter.h"

#include <cmath>
#include <cstddef>
#include <numbers>

#include "epoch_order.h"

namespace mib::train {

int jitter_phase_rows(const PhaseJitter& jitter, std::uint64_t seed, int epoch, long long batch,
                      int n, int input_size, int begin, int keys, int channels, float* x) {
  if (!(jitter.share > 0.0) || keys <= 0 || channels <= 0) return 0;
  int jittered = 0;
  for (int i = 0; i < n; ++i) {
    // The stream of row i in this batch; other draws (dropout) use other salts of mix_seed.
    const std::uint64_t row_seed =
        mix_seed(seed, (static_cast<std::uint64_t>(epoch) << 32) + 11,
                 static_cast<std::uint64_t>(batch) * 65536u + static_cast<std::uint64_t>(i));
    if (unit_interval(mix_seed(row_seed, 0)) >= jitter.share) continue;
    float* row = x + static_cast<std::size_t>(i) * static_cast<std::size_t>(input_size) +
                 static_cast<std::size_t>(begin);
    for (int c = 0; c < channels; ++c) {
      const auto salt = static_cast<std::uint64_t>(c) * 2u + 1u;
      const double turn = (2.0 * unit_interval(mix_seed(row_seed, salt)) - 1.0) * jitter.max_turn;
      const double scale =
          1.0 + (2.0 * unit_interval(mix_seed(row_seed, salt + 1u)) - 1.0) * jitter.max_scale;
      const double angle = 2.0 * std::numbers::pi * turn;
      // (a sin(q + d), a cos(q + d)) from (a sin q, a cos q), times the amplitude factor.
      const double cos_d = scale * std::cos(angle), sin_d = scale * std::sin(angle);
      for (int k = 0; k < keys; ++k) {
        float* pair = row + static_cast<std::size_t>((k * channels + c) * 2);
        const double s = pair[0], co = pair[1];
        pair[0] = static_cast<float>(s * cos_d + co * sin_d);
        pair[1] = static_cast<float>(co * cos_d - s * sin_d);
      }
    }
    ++jittered;
  }
  return jittered;
}

}  // namespace mib::train
