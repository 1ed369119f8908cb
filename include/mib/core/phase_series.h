// Per-frame phase parameters of a clip: for each of P channels a phase in [0, 1), a frequency (Hz),
// an amplitude and an offset, as the Periodic Autoencoder (or the contact-phase fit) gives them.
//
// The network reads the phase manifold: per channel the 2-D point a * (sin 2 pi p, cos 2 pi p)
// (phase 0 points "up", (0, 1), and phases advance clockwise). Offsets are kept for completeness
// but not used by the network.
#ifndef MIB_CORE_PHASE_SERIES_H_
#define MIB_CORE_PHASE_SERIES_H_

#include <Eigen/Core>

namespace mib {

struct PhaseSeries {
  double fps = 30.0;
  // Rows are frames, columns channels.
  Eigen::MatrixXf phase;      // cycles, in [0, 1)
  Eigen::MatrixXf frequency;  // Hz, >= 0
  Eigen::MatrixXf amplitude;  // >= 0
  Eigen::MatrixXf offset;

  int num_frames() const { return static_cast<int>(phase.rows()); }
  int num_channels() const { return static_cast<int>(phase.cols()); }
  // Allocates all four matrices, zero-filled.
  void resize(int frames, int channels);
};

// The phase of `series` at any frame index. Inside the clip it is the stored value; outside, the
// phase is continued at the boundary frame's frequency (p(boundary) + f * dt * distance, wrapped),
// while amplitude and frequency are those of the reflected frame (time reflection).
struct PhaseSample {
  float phase = 0.0f;
  float frequency = 0.0f;
  float amplitude = 0.0f;
};
PhaseSample phase_sample(const PhaseSeries& series, int frame, int channel);

// Writes the 2-D manifold points of all channels at `frame` into out[2c], out[2c + 1].
void phase_manifold(const PhaseSeries& series, int frame, float* out);

// Wraps a phase (in cycles) into [0, 1).
float wrap_phase(double phase);

// The shortest signed difference b - a in cycles, in (-0.5, 0.5].
float phase_difference(float a, float b);

}  // namespace mib

#endif  // MIB_CORE_PHASE_SERIES_H_
