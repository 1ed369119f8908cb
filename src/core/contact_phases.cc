#include "mib/core/contact_phases.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "mib/core/contacts.h"
#include "mib/core/filter.h"

namespace mib {
namespace {

constexpr double kTwoPi = 6.283185307179586;
// Below this range (the signal is O(1) after standardisation) a window holds no contact change,
// only the filter's decaying ringing: there is nothing periodic to fit.
constexpr double kFlatRange = 1e-3;
// Keeps the 3 x 3 normal equations solvable when sin and cos are nearly collinear with the
// constant (low frequencies over short windows); relative to the window length.
constexpr double kRidge = 1e-6;

// Sums over the window that the least-squares fit at one frequency needs.
struct WindowSums {
  double ss = 0, sc = 0, cc = 0, s = 0, c = 0, ys = 0, yc = 0;
};

struct Window {
  const std::vector<double>* y;
  int first, last, centre;
  double fps;
  double count, sum_y, sum_yy, y_min, y_max;
};

WindowSums window_sums(const Window& w, double frequency) {
  // sin/cos of 2 pi F (j - centre) / fps by rotation: one sincos per window, not per sample.
  const double step = kTwoPi * frequency / w.fps;
  const double step_sin = std::sin(step), step_cos = std::cos(step);
  double sn = std::sin(step * (w.first - w.centre));
  double cs = std::cos(step * (w.first - w.centre));
  WindowSums sums;
  const std::vector<double>& y = *w.y;
  for (int j = w.first; j <= w.last; ++j) {
    sums.ss += sn * sn;
    sums.sc += sn * cs;
    sums.cc += cs * cs;
    sums.s += sn;
    sums.c += cs;
    sums.ys += y[j] * sn;
    sums.yc += y[j] * cs;
    const double next_sn = sn * step_cos + cs * step_sin;
    cs = cs * step_cos - sn * step_sin;
    sn = next_sn;
  }
  return sums;
}

// The bounded least-squares fit y ~ a sin + b cos + B at one frequency, and its residual.
struct LinearFit {
  double a = 0, b = 0, offset = 0, residual = 0;
};

LinearFit fit_at(const Window& w, double frequency) {
  const WindowSums s = window_sums(w, frequency);
  Eigen::Matrix3d normal;
  normal << s.ss, s.sc, s.s, s.sc, s.cc, s.c, s.s, s.c, w.count;
  const Eigen::Vector3d rhs(s.ys, s.yc, w.sum_y);
  Eigen::Matrix3d regularised = normal;
  regularised(0, 0) += kRidge * w.count;
  regularised(1, 1) += kRidge * w.count;
  Eigen::Vector3d beta = regularised.ldlt().solve(rhs);
  if (!beta.allFinite()) beta = Eigen::Vector3d(0.0, 0.0, w.sum_y / w.count);
  // Bounds: A <= max - min, then the best offset for the clamped (a, b), within [min, max].
  const double max_amplitude = w.y_max - w.y_min;
  const double amplitude = std::hypot(beta[0], beta[1]);
  if (amplitude > max_amplitude) beta.head<2>() *= max_amplitude / amplitude;
  beta[2] = (w.sum_y - beta[0] * s.s - beta[1] * s.c) / w.count;
  beta[2] = std::clamp(beta[2], w.y_min, w.y_max);
  LinearFit fit;
  fit.a = beta[0];
  fit.b = beta[1];
  fit.offset = beta[2];
  // |y - X beta|^2 from the sums alone.
  fit.residual = std::max(0.0, w.sum_yy - 2.0 * beta.dot(rhs) + beta.dot(normal * beta));
  return fit;
}

// Centred mean of `values` weighted by a Gaussian over +-radius samples (sigma = radius / 2),
// renormalised where the window leaves the clip.
std::vector<double> gaussian_smooth(const std::vector<double>& values, int radius) {
  const int n = static_cast<int>(values.size());
  if (radius < 1) return values;
  std::vector<double> kernel(2 * radius + 1);
  const double sigma = 0.5 * radius;
  for (int k = -radius; k <= radius; ++k) {
    kernel[k + radius] = std::exp(-0.5 * (k / sigma) * (k / sigma));
  }
  std::vector<double> out(n);
  for (int i = 0; i < n; ++i) {
    double sum = 0.0, weight = 0.0;
    for (int k = std::max(-radius, -i); k <= std::min(radius, n - 1 - i); ++k) {
      sum += kernel[k + radius] * values[i + k];
      weight += kernel[k + radius];
    }
    out[i] = sum / weight;
  }
  return out;
}

// (c - mean) / std over a centred window of `half` samples each side; 0 where std = 0.
std::vector<double> standardise(const std::vector<double>& c, int half) {
  const int n = static_cast<int>(c.size());
  std::vector<double> prefix(n + 1, 0.0), prefix_sq(n + 1, 0.0);
  for (int i = 0; i < n; ++i) {
    prefix[i + 1] = prefix[i] + c[i];
    prefix_sq[i + 1] = prefix_sq[i] + c[i] * c[i];
  }
  std::vector<double> out(n, 0.0);
  for (int i = 0; i < n; ++i) {
    const int lo = std::max(0, i - half), hi = std::min(n - 1, i + half);
    const double count = hi - lo + 1;
    const double mean = (prefix[hi + 1] - prefix[lo]) / count;
    const double variance = (prefix_sq[hi + 1] - prefix_sq[lo]) / count - mean * mean;
    // Binary signals: the smallest non-zero variance in a window of m samples is (m - 1) / m^2.
    if (variance > 1e-9) out[i] = (c[i] - mean) / std::sqrt(variance);
  }
  return out;
}

// Length (frames) of the run of equal contact values each frame belongs to.
std::vector<double> state_lengths(const std::vector<double>& c) {
  const int n = static_cast<int>(c.size());
  std::vector<double> lengths(n);
  for (int start = 0; start < n;) {
    int end = start;
    while (end + 1 < n && c[end + 1] == c[start]) ++end;
    for (int i = start; i <= end; ++i) lengths[i] = end - start + 1;
    start = end + 1;
  }
  return lengths;
}

Eigen::MatrixXd lowpass(const Eigen::MatrixXd& signal, double fps, double cutoff_hz) {
  return butterworth_lowpass_zero_phase(signal.cast<float>(), fps, cutoff_hz).cast<double>();
}

}  // namespace

SinusoidFit fit_sinusoid(const std::vector<double>& y, int first, int last, int centre, double fps,
                         const ContactPhaseOptions& options) {
  first = std::max(first, 0);
  last = std::min(last, static_cast<int>(y.size()) - 1);
  Window w{&y, first, last, centre, fps, 0.0, 0.0, 0.0, 0.0, 0.0};
  SinusoidFit result;
  if (last - first + 1 < 4 || !(fps > 0.0)) {
    for (int j = first; j <= last; ++j) result.offset += y[j] / (last - first + 1);
    return result;
  }
  w.count = last - first + 1;
  w.y_min = w.y_max = y[first];
  for (int j = first; j <= last; ++j) {
    w.sum_y += y[j];
    w.sum_yy += y[j] * y[j];
    w.y_min = std::min(w.y_min, y[j]);
    w.y_max = std::max(w.y_max, y[j]);
  }
  result.offset = w.sum_y / w.count;
  if (!(w.y_max - w.y_min >= kFlatRange)) return result;  // also catches NaN input

  // Grid search in log-frequency, then golden-section refinement between the grid neighbours.
  const int candidates = std::max(2, options.frequency_candidates);
  const double log_min = std::log(options.min_frequency_hz);
  const double log_step = (std::log(options.max_frequency_hz) - log_min) / (candidates - 1);
  auto grid = [&](int k) { return std::exp(log_min + log_step * k); };
  int best = 0;
  double best_residual = fit_at(w, grid(0)).residual;
  for (int k = 1; k < candidates; ++k) {
    const double residual = fit_at(w, grid(k)).residual;
    if (residual < best_residual) {
      best_residual = residual;
      best = k;
    }
  }
  double lo = grid(std::max(0, best - 1)), hi = grid(std::min(candidates - 1, best + 1));
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
  double f1 = fit_at(w, x1).residual, f2 = fit_at(w, x2).residual;
  for (int it = 0; it < options.refine_iterations; ++it) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - ratio * (hi - lo);
      f1 = fit_at(w, x1).residual;
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + ratio * (hi - lo);
      f2 = fit_at(w, x2).residual;
    }
  }
  // The refinement may land in a worse local dip than the grid point; keep whichever is better.
  double frequency = f1 < f2 ? x1 : x2;
  LinearFit fit = fit_at(w, frequency);
  if (fit.residual > best_residual) {
    frequency = grid(best);
    fit = fit_at(w, frequency);
  }
  // a sin + b cos = A sin(x - 2 pi S) with a = A cos 2 pi S, b = -A sin 2 pi S.
  result.amplitude = std::hypot(fit.a, fit.b);
  result.frequency = std::clamp(frequency, options.min_frequency_hz, options.max_frequency_hz);
  result.shift = result.amplitude > 0.0 ? std::atan2(-fit.b, fit.a) / kTwoPi : 0.0;
  if (result.shift <= -0.5) result.shift += 1.0;
  result.offset = fit.offset;
  result.residual = fit.residual;
  return result;
}

Eigen::MatrixXd contact_sensor_speeds(const MotionSequence& sequence) {
  const int n = sequence.num_frames();
  const int sensors = static_cast<int>(sequence.sensors.size());
  Eigen::MatrixXd speeds = Eigen::MatrixXd::Zero(n, sensors);
  if (n < 2) return speeds;
  const Skeleton& skeleton = sequence.clip.skeleton;
  for (int s = 0; s < sensors; ++s) {
    Vec3 previous = contact_sensor_position(skeleton, sequence.poses[0], sequence.sensors[s]);
    for (int i = 1; i < n; ++i) {
      const Vec3 current =
          contact_sensor_position(skeleton, sequence.poses[i], sequence.sensors[s]);
      speeds(i, s) = (current - previous).norm() * sequence.fps();
      previous = current;
    }
    speeds(0, s) = speeds(1, s);
  }
  return speeds;
}

PhaseSeries contact_phases(const std::vector<std::vector<float>>& contacts,
                           const Eigen::MatrixXd& speeds, double fps,
                           const ContactPhaseOptions& options) {
  const int n = static_cast<int>(contacts.size());
  const int channels =
      n > 0 ? static_cast<int>(contacts[0].size()) : static_cast<int>(speeds.cols());
  PhaseSeries series;
  series.fps = fps;
  series.resize(n, channels);
  if (n == 0 || !(fps > 0.0)) return series;
  // Without one speed per frame and sensor the amplitude is the fitted wave's alone.
  const bool have_speeds = speeds.rows() == n && speeds.cols() >= channels;

  const int standardise_half =
      std::max(1, static_cast<int>(std::lround(0.5 * options.standardise_window_s * fps)));
  const int smoothing =
      std::max(1, static_cast<int>(std::lround(options.smoothing_radius_s * fps)));
  const double min_radius = std::max(2.0, options.min_window_radius_s * fps);
  const double max_radius = std::max(min_radius, options.max_window_radius_s * fps);

  Eigen::MatrixXd standardised(n, channels);
  std::vector<std::vector<double>> binary(channels, std::vector<double>(n));
  for (int s = 0; s < channels; ++s) {
    for (int i = 0; i < n; ++i) {
      binary[s][i] = s < static_cast<int>(contacts[i].size()) && contacts[i][s] > 0.5f ? 1.0 : 0.0;
    }
    const std::vector<double> z = standardise(binary[s], standardise_half);
    for (int i = 0; i < n; ++i) standardised(i, s) = z[i];
  }
  const Eigen::MatrixXd filtered = lowpass(standardised, fps, options.cutoff_hz);

  Eigen::MatrixXd phase_vectors(n, 2 * channels), amplitudes(n, channels), frequencies(n, channels);
  for (int s = 0; s < channels; ++s) {
    std::vector<double> y(n);
    for (int i = 0; i < n; ++i) y[i] = filtered(i, s);
    const std::vector<double> radii = gaussian_smooth(state_lengths(binary[s]), smoothing);
    std::vector<double> fitted_amplitude(n), peak_speed(n);
    double phase = 0.0;
    for (int i = 0; i < n; ++i) {
      const int radius = static_cast<int>(
          std::lround(std::clamp(options.window_radius_states * radii[i], min_radius, max_radius)));
      const int first = std::max(0, i - radius), last = std::min(n - 1, i + radius);
      const SinusoidFit fit = fit_sinusoid(y, first, last, i, fps, options);
      // A flat window has no cycle: hold the phase, so it neither jumps nor runs without a cause.
      if (fit.frequency > 0.0) phase = wrap_phase(-fit.shift);
      fitted_amplitude[i] = fit.amplitude;
      frequencies(i, s) = fit.frequency;
      series.offset(i, s) = static_cast<float>(fit.offset);
      phase_vectors(i, 2 * s) = std::sin(kTwoPi * phase);
      phase_vectors(i, 2 * s + 1) = std::cos(kTwoPi * phase);
      double peak = have_speeds ? 0.0 : 1.0;
      if (have_speeds) {
        for (int j = first; j <= last; ++j) peak = std::max(peak, speeds(j, s));  // skips NaN
      }
      peak_speed[i] = std::isfinite(peak) ? peak : 0.0;
    }
    const std::vector<double> smoothed = gaussian_smooth(fitted_amplitude, smoothing);
    for (int i = 0; i < n; ++i) amplitudes(i, s) = smoothed[i] * peak_speed[i];
  }

  const Eigen::MatrixXd smooth_vectors = lowpass(phase_vectors, fps, options.cutoff_hz);
  const Eigen::MatrixXd smooth_amplitudes = lowpass(amplitudes, fps, options.cutoff_hz);
  const Eigen::MatrixXd smooth_frequencies = lowpass(frequencies, fps, options.cutoff_hz);
  for (int s = 0; s < channels; ++s) {
    for (int i = 0; i < n; ++i) {
      double x = smooth_vectors(i, 2 * s), z = smooth_vectors(i, 2 * s + 1);
      // Opposite vectors on neighbouring frames can cancel; then the unfiltered one is the answer.
      if (!(std::hypot(x, z) > 1e-6)) {
        x = phase_vectors(i, 2 * s);
        z = phase_vectors(i, 2 * s + 1);
      }
      series.phase(i, s) = wrap_phase(std::atan2(x, z) / kTwoPi);
      series.amplitude(i, s) = static_cast<float>(std::max(0.0, smooth_amplitudes(i, s)));
      // Held (flat) frames have frequency 0 and keep it; the filter would smear the neighbours'.
      const double f = frequencies(i, s) > 0.0
                           ? std::clamp(smooth_frequencies(i, s), options.min_frequency_hz,
                                        options.max_frequency_hz)
                           : 0.0;
      series.frequency(i, s) = static_cast<float>(f);
    }
  }
  return series;
}

PhaseSeries contact_phases(const MotionSequence& sequence, const ContactPhaseOptions& options) {
  return contact_phases(sequence.contacts, contact_sensor_speeds(sequence), sequence.fps(),
                        options);
}

}  // namespace mib
