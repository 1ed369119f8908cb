// Zero-phase low-pass filtering of sampled signals (a 2nd-order Butterworth run forwards and
// backwards), used to smooth the Periodic Autoencoder's velocity curves and contact signals.
#ifndef MIB_CORE_FILTER_H_
#define MIB_CORE_FILTER_H_

#include <Eigen/Core>

namespace mib {

// Filters every column of `signal` (rows are samples at `sample_rate` Hz) with a 2nd-order
// Butterworth low-pass at `cutoff_hz`, forwards then backwards, so there is no phase lag. The ends
// are padded by odd reflection to avoid start-up transients. A cutoff at or above the Nyquist
// frequency returns the signal unchanged.
Eigen::MatrixXf butterworth_lowpass_zero_phase(const Eigen::MatrixXf& signal, double sample_rate,
                                               double cutoff_hz);

}  // namespace mib

#endif  // MIB_CORE_FILTER_H_
