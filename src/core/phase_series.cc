#include "mib/core/phase_series.h"

#include <cmath>

#include "mib/core/character_root.h"

namespace mib {

void PhaseSeries::resize(int frames, int channels) {
  phase = Eigen::MatrixXf::Zero(frames, channels);
  frequency = Eigen::MatrixXf::Zero(frames, channels);
  amplitude = Eigen::MatrixXf::Zero(frames, channels);
  offset = Eigen::MatrixXf::Zero(frames, channels);
}

float wrap_phase(double phase) {
  double wrapped = phase - std::floor(phase);
  if (wrapped >= 1.0) wrapped = 0.0;  // floor rounding on values just below an integer
  return static_cast<float>(wrapped);
}

float phase_difference(float a, float b) {
  double d = static_cast<double>(b) - a;
  d -= std::round(d);
  if (d <= -0.5) d += 1.0;
  return static_cast<float>(d);
}

PhaseSample phase_sample(const PhaseSeries& series, int frame, int channel) {
  const int n = series.num_frames();
  const int mirrored = reflect_index(frame, n);
  PhaseSample sample;
  sample.frequency = series.frequency(mirrored, channel);
  sample.amplitude = series.amplitude(mirrored, channel);
  if (frame >= 0 && frame < n) {
    sample.phase = series.phase(frame, channel);
  } else {
    // Reflecting a phase in time would run it backwards; continue it at the boundary's rate.
    const int boundary = frame < 0 ? 0 : n - 1;
    const double steps = frame - boundary;
    sample.phase = wrap_phase(series.phase(boundary, channel) +
                              series.frequency(boundary, channel) * steps / series.fps);
  }
  return sample;
}

void phase_manifold(const PhaseSeries& series, int frame, float* out) {
  constexpr double kTwoPi = 6.283185307179586;
  for (int c = 0; c < series.num_channels(); ++c) {
    const PhaseSample s = phase_sample(series, frame, c);
    out[2 * c] = static_cast<float>(s.amplitude * std::sin(kTwoPi * s.phase));
    out[2 * c + 1] = static_cast<float>(s.amplitude * std::cos(kTwoPi * s.phase));
  }
}

}  // namespace mib
