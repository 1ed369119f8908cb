#include "mib/eval/position_stats.h"

#include <cmath>

namespace mib::eval {

PositionStatsAccumulator::PositionStatsAccumulator(int num_joints)
    : num_joints_(num_joints),
      shift_(static_cast<size_t>(num_joints), Vec3::Zero()),
      sum_(static_cast<size_t>(num_joints), Vec3::Zero()),
      sum_sq_(static_cast<size_t>(num_joints), Vec3::Zero()) {}

void PositionStatsAccumulator::add(const GlobalMotion& motion) {
  for (int f = 0; f < motion.num_frames; ++f) {
    if (count_ == 0) {
      // Sums of squares around a typical sample keep their precision far from the origin.
      for (int j = 0; j < num_joints_; ++j) shift_[static_cast<size_t>(j)] = motion.position(f, j);
    }
    for (int j = 0; j < num_joints_; ++j) {
      const size_t i = static_cast<size_t>(j);
      const Vec3 d = motion.position(f, j) - shift_[i];
      sum_[i] += d;
      sum_sq_[i] += d.cwiseProduct(d);
    }
    ++count_;
  }
}

PositionStats PositionStatsAccumulator::finish(bool sample_std) const {
  PositionStats stats;
  stats.samples = count_;
  stats.mean.assign(static_cast<size_t>(num_joints_), Vec3::Zero());
  stats.std.assign(static_cast<size_t>(num_joints_), Vec3::Ones());
  if (count_ == 0) return stats;
  const double n = static_cast<double>(count_);
  const double divisor = sample_std && count_ > 1 ? n - 1.0 : n;
  for (int j = 0; j < num_joints_; ++j) {
    const size_t i = static_cast<size_t>(j);
    const Vec3 mean_shifted = sum_[i] / n;
    stats.mean[i] = mean_shifted + shift_[i];
    for (int a = 0; a < 3; ++a) {
      const double variance = (sum_sq_[i][a] - n * mean_shifted[a] * mean_shifted[a]) / divisor;
      const double deviation = variance > 0.0 ? std::sqrt(variance) : 0.0;
      stats.std[i][a] = deviation > 1e-12 ? deviation : 1.0;
    }
  }
  return stats;
}

}  // namespace mib::eval
