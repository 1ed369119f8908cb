#include "phase_rollout.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "epoch_order.h"

namespace mib::train {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Where the (sin, cos) pair of key `key` (0..12), channel `c` starts in an input row.
int phase_pair(const FeatureLayout& layout, int key, int c) {
  return layout.block(InputBlock::kPhases).offset + (key * layout.dims().phase_channels + c) * 2;
}

PhaseSample read_pair(const float* pair) {
  PhaseSample p;
  p.amplitude = std::hypot(pair[0], pair[1]);
  p.phase = p.amplitude > 0.0f ? wrap_phase(std::atan2(pair[0], pair[1]) / kTwoPi) : 0.0f;
  return p;
}

void write_pair(const PhaseSample& p, float* pair) {
  pair[0] = static_cast<float>(p.amplitude * std::sin(kTwoPi * p.phase));
  pair[1] = static_cast<float>(p.amplitude * std::cos(kTwoPi * p.phase));
}

}  // namespace

SequenceFrames::SequenceFrames(const std::vector<DatasetSequence>& sequences) {
  std::vector<size_t> order(sequences.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return sequences[a].first_sample < sequences[b].first_sample;
  });
  for (const size_t i : order) {
    first_.push_back(sequences[i].first_sample);
    count_.push_back(sequences[i].samples);
  }
}

int SequenceFrames::frame(long long row) const {
  const auto after = std::upper_bound(first_.begin(), first_.end(), row);
  if (after == first_.begin()) return -1;
  const size_t i = static_cast<size_t>(after - first_.begin()) - 1;
  const long long f = row - first_[i];
  return f < count_[i] ? static_cast<int>(f) : -1;
}

std::vector<RolloutRow> phase_rollout_rows(double share, int max_steps, std::uint64_t seed,
                                           int epoch, long long batch,
                                           std::span<const long long> ids,
                                           const SequenceFrames& frames) {
  std::vector<RolloutRow> rows;
  if (!(share > 0.0) || max_steps <= 0) return rows;
  for (size_t i = 0; i < ids.size(); ++i) {
    // Salt 17: other per-row draws (jitter, dropout) use other salts of mix_seed.
    const std::uint64_t row_seed =
        mix_seed(seed, (static_cast<std::uint64_t>(epoch) << 32) + 17,
                 static_cast<std::uint64_t>(batch) * 65536u + static_cast<std::uint64_t>(i));
    if (unit_interval(mix_seed(row_seed, 0)) >= share) continue;
    const int drawn =
        1 +
        std::min(max_steps - 1, static_cast<int>(unit_interval(mix_seed(row_seed, 1)) * max_steps));
    const int steps = std::min(drawn, frames.frame(ids[i]));
    if (steps < 1) continue;
    rows.push_back({static_cast<int>(i), steps});
  }
  return rows;
}

RolledPhases::RolledPhases(const FeatureLayout& layout, int samples_per_key)
    : layout_(&layout),
      channels_(layout.dims().phase_channels),
      samples_per_key_(std::max(1, samples_per_key)),
      keys_(static_cast<size_t>(kPhaseUpdateKeys * channels_)),
      updates_(keys_.size()) {}

void RolledPhases::begin(const float* x) {
  for (int k = 0; k < kPhaseUpdateKeys; ++k) {
    for (int c = 0; c < channels_; ++c) {
      keys_[static_cast<size_t>(k * channels_ + c)] =
          read_pair(x + phase_pair(*layout_, kFirstPhaseUpdateKey + k, c));
    }
  }
  now_history_.assign(keys_.begin(), keys_.begin() + channels_);
}

void RolledPhases::write(float* x) const {
  for (int k = 0; k < kPhaseUpdateKeys; ++k) {
    for (int c = 0; c < channels_; ++c) {
      write_pair(keys_[static_cast<size_t>(k * channels_ + c)],
                 x + phase_pair(*layout_, kFirstPhaseUpdateKey + k, c));
    }
  }
  // Past key k lies (6 - k) keys back; the runtime's past samples hold the now key of the step
  // that many frames ago.
  const int taken = steps_taken();
  for (int k = kFirstPhaseUpdateKey - 1; k >= 0; --k) {
    const int back = (kFirstPhaseUpdateKey - k) * samples_per_key_;
    if (back > taken) break;
    const PhaseSample* now = now_history_.data() + static_cast<size_t>((taken - back) * channels_);
    for (int c = 0; c < channels_; ++c) write_pair(now[c], x + phase_pair(*layout_, k, c));
  }
}

void RolledPhases::step(const float* y, double dt) {
  const Eigen::Map<const Eigen::VectorXf> output(y, layout_->output_size());
  decode_phase_update(*layout_, output, updates_);
  for (size_t i = 0; i < keys_.size(); ++i) {
    apply_phase_update(updates_[i], dt, kPhaseStepPull, &keys_[i]);
  }
  now_history_.insert(now_history_.end(), keys_.begin(), keys_.begin() + channels_);
}

}  // namespace mib::train
