#include "mib/core/filter.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace mib {
namespace {

struct Biquad {
  double b0, b1, b2, a1, a2;
};

// Bilinear-transform design of a 2nd-order Butterworth low-pass.
Biquad design_lowpass(double sample_rate, double cutoff_hz) {
  const double k = std::tan(3.14159265358979323846 * cutoff_hz / sample_rate);
  const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
  Biquad q;
  q.b0 = k * k * norm;
  q.b1 = 2.0 * q.b0;
  q.b2 = q.b0;
  q.a1 = 2.0 * (k * k - 1.0) * norm;
  q.a2 = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
  return q;
}

// Runs the filter over `x` in place, starting from the steady state of its first value (the
// filter's DC gain is 1, so a constant input passes unchanged from the first sample).
void run(const Biquad& q, std::vector<double>& x) {
  if (x.empty()) return;
  double x1 = x[0], x2 = x[0], y1 = x[0], y2 = x[0];
  for (double& value : x) {
    const double y = q.b0 * value + q.b1 * x1 + q.b2 * x2 - q.a1 * y1 - q.a2 * y2;
    x2 = x1;
    x1 = value;
    y2 = y1;
    y1 = y;
    value = y;
  }
}

}  // namespace

Eigen::MatrixXf butterworth_lowpass_zero_phase(const Eigen::MatrixXf& signal, double sample_rate,
                                               double cutoff_hz) {
  const int n = static_cast<int>(signal.rows());
  if (n < 2 || !(cutoff_hz > 0.0) || cutoff_hz >= 0.5 * sample_rate) return signal;
  const Biquad q = design_lowpass(sample_rate, cutoff_hz);
  const int pad = std::min(9, n - 1);
  Eigen::MatrixXf out(signal.rows(), signal.cols());
  std::vector<double> x(n + 2 * pad);
  for (int c = 0; c < signal.cols(); ++c) {
    const double first = signal(0, c);
    const double last = signal(n - 1, c);
    for (int i = 0; i < pad; ++i) {
      x[i] = 2.0 * first - signal(pad - i, c);
      x[n + pad + i] = 2.0 * last - signal(n - 2 - i, c);
    }
    for (int i = 0; i < n; ++i) x[pad + i] = signal(i, c);
    run(q, x);
    std::reverse(x.begin(), x.end());
    run(q, x);
    std::reverse(x.begin(), x.end());
    for (int i = 0; i < n; ++i) out(i, c) = static_cast<float>(x[pad + i]);
  }
  return out;
}

}  // namespace mib
