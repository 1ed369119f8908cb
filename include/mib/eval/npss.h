// NPSS, the normalised power spectrum similarity (Gopalakrishnan et al. 2019), as the LaFAN1
// benchmark computes it.
//
// For each (window, dimension) of the flattened global quaternions (joint-major, w x y z) over the
// transition frames: the DFT along time over all T bins, and as "power" the square of its REAL part
// (the reference squares np.real(fft), not the magnitude; kept for comparability); each spectrum is
// normalised to sum 1, both are cumulatively summed, and the L1 distance between the cumulative
// spectra is the EMD. The score is the mean EMD over all (window, dimension) pairs weighted by the
// ground truth's total power. A spectrum of zero total power (the reference would divide by zero)
// is taken as all zeros.
//
// Transitions are short (up to a few hundred frames), so the DFT is a product with a cached
// cosine matrix rather than an FFT: exact to rounding and fast in Eigen.
#ifndef MIB_EVAL_NPSS_H_
#define MIB_EVAL_NPSS_H_

#include <Eigen/Core>

#include "mib/eval/global_motion.h"
#include "mib/eval/metrics.h"

namespace mib::eval {

// Real part of the DFT of each column of `signal` (T rows = time): out(k, d) = sum_t signal(t, d)
// cos(2 pi k t / T).
Eigen::MatrixXd dft_real(const Eigen::MatrixXd& signal);

// The signal NPSS reads from a motion: T x (4 * joints), columns w, x, y, z per joint.
Eigen::MatrixXd flattened_quaternions(const GlobalMotion& motion);

// Adds each dimension's EMD with the truth's total power as weight. Both have the same shape.
void accumulate_npss(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& predicted,
                     MeanAccumulator* out);
void accumulate_npss(const GlobalMotion& truth, const GlobalMotion& predicted,
                     MeanAccumulator* out);

}  // namespace mib::eval

#endif  // MIB_EVAL_NPSS_H_
