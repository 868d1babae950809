// Zero-lag Butterworth low-pass of sampled trajectories (private to export/).
//
// The filter is scipy.signal.butter(order, Wn) (bilinear transform of the
// analog Butterworth prototype with pre-warping) run forward and backward as
// scipy.signal.filtfilt does (odd extension of padlen = 3·(order + 1) samples at
// both ends, the initial state of lfilter_zi scaled by the first sample), so the
// result equals scipy's to rounding (tests/export/biomech_formats_test.py).
//
// Two passes square the magnitude response: a filter designed at fc would be at
// −6 dB there. The cutoff is therefore corrected so that the two-pass response
// is −3 dB at the requested fc: with the digital Butterworth's
// |H(ω)|² = 1 / (1 + (tan(ω/2) / tan(ωc/2))^(2N)), |H|⁴ = ½ at ω = 2π fc/fs needs
//     tan(ωc/2) = tan(π fc/fs) / (√2 − 1)^(1/(2N))
// (Winter's correction, exact for the warped frequency); for N = 4, ωc ≈ 1.116·ω.
//
// Gaps (NaN samples) are not smeared: each run of finite samples between gaps is
// filtered on its own (a run shorter than padlen + 1 with padlen = run − 1, a
// single sample left as it is), and gaps stay gaps.
#pragma once

#include <vector>

namespace kcgmm::exporting {

struct Butterworth {
  std::vector<double> b, a;  // transfer function, a[0] = 1
};

// The design above for cutoff `cutoff_hz` at sampling rate `rate_hz`; with
// corrected = false, scipy.signal.butter(order, cutoff / (rate / 2)) itself.
// Throws OptionError when the (corrected) cutoff is not below the Nyquist rate.
Butterworth design_lowpass(double cutoff_hz, double rate_hz, int order, bool corrected = true);

// scipy.signal.filtfilt(b, a, x, padtype="odd", padlen=min(3·max(len(a), len(b)), len(x) − 1)).
std::vector<double> filtfilt(const Butterworth& filter, const std::vector<double>& x);

// filtfilt on every run of finite values of `x`; NaNs stay.
std::vector<double> filtfilt_runs(const Butterworth& filter, const std::vector<double>& x);

}  // namespace kcgmm::exporting
