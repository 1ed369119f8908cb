// Contact-based phases: one phase channel per contact sensor, fitted to when the sensor touches
// the ground. This is the "contact phases" baseline of the paper's ablation (after the local motion
// phases of Starke et al. 2020), an alternative to the Periodic Autoencoder's learned phases with
// the same output (a PhaseSeries), so the dataset builder can use either.
//
// Per sensor, from its binary contact signal c (1 = in contact):
//   1. standardise c in a 1 s sliding window, (c - mean) / std, with 0 where the window is
//      constant (std = 0), so a sensor that never changes carries no signal;
//   2. low-pass it at 4 Hz (zero-phase Butterworth, filter.h);
//   3. on every frame, fit y(t) = A sin(2 pi (F t - S)) + B over a window around the frame. Its
//      half-width is twice the length of the current contact state (smoothed with a Gaussian over
//      +-1 s, clamped to [0.25 s, 2 s]): a state is about half a cycle, so the window spans about
//      two cycles. (One cycle, as a window of one state length each side would give, leaves the
//      frequency of a square-ish wave uncertain by +-20 %; two cycles bring that to a few %.)
//   4. phase = (F t - S) mod 1 at the frame; amplitude = the Gaussian-smoothed A times the
//      sensor's largest speed in the window (a foot that barely moves gets a small amplitude);
//   5. low-pass the phase vectors (sin, cos; re-normalised to read the phase back), the
//      amplitudes and the frequencies at 4 Hz.
//
// The fit is deterministic (where the reference uses an evolutionary optimiser): for each of a
// grid of log-spaced frequencies the best (A cos 2 pi S, A sin 2 pi S, B) is a 3 x 3 linear least
// squares problem with a closed-form solution; the best grid frequency is refined by a
// golden-section search, and A, B are kept within their bounds (A in [0, max - min], B in
// [min, max] of the window's signal, F in [1/4, 4] Hz, S in (-0.5, 0.5]).
//
// A window whose signal is flat (the sensor never changes state within it: hands while walking,
// feet while standing) has no cycle. There the amplitude is 0, the frequency 0, and the phase holds
// its last fitted value (0 before the first), so it neither jumps nor runs without a cause. All
// outputs are finite for any input.
//
// Phase convention as in phase_series.h: the fitted sinusoid at a frame is A sin(2 pi p) + B, so a
// touch-down is near p = 0, the middle of the contact near 0.25, the lift-off near 0.5. Channels
// are the sequence's sensors in profile order; frequency = F (Hz), offset = B.
#ifndef MIB_CORE_CONTACT_PHASES_H_
#define MIB_CORE_CONTACT_PHASES_H_

#include <Eigen/Core>
#include <vector>

#include "mib/core/motion_sequence.h"
#include "mib/core/phase_series.h"

namespace mib {

struct ContactPhaseOptions {
  double standardise_window_s = 1.0;  // sliding window of step 1 (centred)
  double cutoff_hz = 4.0;             // low-pass of steps 2 and 5
  double min_frequency_hz = 0.25;
  double max_frequency_hz = 4.0;
  int frequency_candidates = 48;    // log-spaced grid over [min, max]
  int refine_iterations = 20;       // golden-section steps around the best grid frequency
  double smoothing_radius_s = 1.0;  // Gaussian smoothing of state lengths and A (+-30 frames at 30)
  // The fit window's half-width, in smoothed contact-state lengths (2: about two cycles in all)...
  double window_radius_states = 2.0;
  // ...clamped: at least 0.25 s, two cycles at the fastest frequency; at most 2 s, so a long
  // stand-still around a single step does not blur seconds of motion into one fit.
  double min_window_radius_s = 0.25;
  double max_window_radius_s = 2.0;
};

// One fitted sinusoid y(t) = amplitude * sin(2 pi (frequency * t - shift)) + offset, t in seconds
// from the window's centre frame.
struct SinusoidFit {
  double amplitude = 0.0;  // A >= 0
  double frequency = 0.0;  // F, Hz
  double shift = 0.0;      // S in (-0.5, 0.5]
  double offset = 0.0;     // B
  double residual = 0.0;   // sum of squared errors over the window
};

// Fits the sinusoid to y[first..last] (inclusive), sampled at `fps`, with t = 0 at sample
// `centre`. A window whose signal is flat (max - min below 1e-3) or shorter than 4 samples has no
// cycle to fit: amplitude 0, frequency 0, offset the mean.
SinusoidFit fit_sinusoid(const std::vector<double>& y, int first, int last, int centre, double fps,
                         const ContactPhaseOptions& options = {});

// The core computation on plain signals: contacts[frame][sensor] in {0, 1} and the sensors' speeds
// (rows frames, columns sensors, any unit: the amplitudes take it; an empty matrix leaves the
// amplitude as the fitted A). Returns one channel per sensor; a non-positive fps gives zeros.
PhaseSeries contact_phases(const std::vector<std::vector<float>>& contacts,
                           const Eigen::MatrixXd& speeds, double fps,
                           const ContactPhaseOptions& options = {});

// Contact phases of a prepared sequence: its contacts, and sensor speeds (m/s) from its poses.
PhaseSeries contact_phases(const MotionSequence& sequence, const ContactPhaseOptions& options = {});

// Speed of every contact sensor of `sequence` (m/s; backward difference, forward on frame 0), the
// speeds contact_phases() weights the amplitudes with. Rows frames, columns sensors.
Eigen::MatrixXd contact_sensor_speeds(const MotionSequence& sequence);

}  // namespace mib

#endif  // MIB_CORE_CONTACT_PHASES_H_
