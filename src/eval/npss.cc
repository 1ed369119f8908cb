#include "mib/eval/npss.h"

#include <cmath>
#include <map>

#include "mib/core/rotation.h"

namespace mib::eval {
namespace {

// cos(2 pi k t / T) for k, t < T. The argument is reduced to (k t mod T) first, so that large
// products keep full precision.
const Eigen::MatrixXd& cosine_matrix(int length) {
  thread_local std::map<int, Eigen::MatrixXd> cache;
  auto found = cache.find(length);
  if (found != cache.end()) return found->second;
  Eigen::MatrixXd matrix(length, length);
  for (int k = 0; k < length; ++k) {
    for (int t = 0; t < length; ++t) {
      const long long phase = (static_cast<long long>(k) * t) % length;
      matrix(k, t) = std::cos(2.0 * kPi * static_cast<double>(phase) / length);
    }
  }
  return cache.emplace(length, std::move(matrix)).first->second;
}

}  // namespace

Eigen::MatrixXd dft_real(const Eigen::MatrixXd& signal) {
  const int length = static_cast<int>(signal.rows());
  if (length == 0) return Eigen::MatrixXd(0, signal.cols());
  return cosine_matrix(length) * signal;
}

Eigen::MatrixXd flattened_quaternions(const GlobalMotion& motion) {
  Eigen::MatrixXd signal(motion.num_frames, 4 * motion.num_joints);
  for (int f = 0; f < motion.num_frames; ++f) {
    for (int j = 0; j < motion.num_joints; ++j) {
      const Quat& q = motion.rotation(f, j);
      signal(f, 4 * j + 0) = q.w();
      signal(f, 4 * j + 1) = q.x();
      signal(f, 4 * j + 2) = q.y();
      signal(f, 4 * j + 3) = q.z();
    }
  }
  return signal;
}

void accumulate_npss(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& predicted,
                     MeanAccumulator* out) {
  const Eigen::ArrayXXd truth_power = dft_real(truth).array().square();
  const Eigen::ArrayXXd predicted_power = dft_real(predicted).array().square();
  const Eigen::Index bins = truth.rows();
  for (Eigen::Index d = 0; d < truth.cols(); ++d) {
    const double truth_total = truth_power.col(d).sum();
    const double predicted_total = predicted_power.col(d).sum();
    const double truth_scale = truth_total > 0.0 ? 1.0 / truth_total : 0.0;
    const double predicted_scale = predicted_total > 0.0 ? 1.0 / predicted_total : 0.0;
    double truth_cdf = 0.0;
    double predicted_cdf = 0.0;
    double emd = 0.0;
    for (Eigen::Index k = 0; k < bins; ++k) {
      truth_cdf += truth_power(k, d) * truth_scale;
      predicted_cdf += predicted_power(k, d) * predicted_scale;
      emd += std::abs(predicted_cdf - truth_cdf);
    }
    out->add(emd, truth_total);
  }
}

void accumulate_npss(const GlobalMotion& truth, const GlobalMotion& predicted,
                     MeanAccumulator* out) {
  accumulate_npss(flattened_quaternions(truth), flattened_quaternions(predicted), out);
}

}  // namespace mib::eval
