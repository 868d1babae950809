// Zero-lag Butterworth low-pass (lowpass.hpp), the steps of scipy.signal's
// butter / lfilter_zi / lfilter / filtfilt.
#include "export/lowpass.hpp"

#include <kcgmm/core/error.hpp>

#include <Eigen/Dense>

#include <cmath>
#include <complex>

namespace kcgmm::exporting {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = 3.14159265358979323846;

// Coefficients of ∏ (x − r), highest power first (numpy.poly).
std::vector<Complex> poly(const std::vector<Complex>& roots) {
  std::vector<Complex> c{1.0};
  for (const Complex& r : roots) {
    c.push_back(0.0);
    for (std::size_t i = c.size() - 1; i > 0; --i) c[i] -= r * c[i - 1];
  }
  return c;
}

// Direct form II transposed with initial state z (scipy.signal.lfilter).
std::vector<double> lfilter(const Butterworth& f, const std::vector<double>& x, std::vector<double> z) {
  const std::size_t n = f.a.size();
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double out = f.b[0] * x[i] + z[0];
    for (std::size_t k = 1; k < n; ++k) z[k - 1] = f.b[k] * x[i] - f.a[k] * out + (k < n - 1 ? z[k] : 0.0);
    y[i] = out;
  }
  return y;
}

// The steady-state initial state for a unit step (scipy.signal.lfilter_zi).
std::vector<double> lfilter_zi(const Butterworth& f) {
  const int n = static_cast<int>(f.a.size()) - 1;
  Eigen::MatrixXd I_minus_A = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd B(n);
  for (int i = 0; i < n; ++i) {
    I_minus_A(i, 0) += f.a[i + 1];              // companion(a).T: first column −a[1:]
    if (i + 1 < n) I_minus_A(i, i + 1) -= 1.0;  // and ones above the diagonal
    B[i] = f.b[i + 1] - f.a[i + 1] * f.b[0];
  }
  const Eigen::VectorXd zi = I_minus_A.partialPivLu().solve(B);
  return std::vector<double>(zi.data(), zi.data() + n);
}

}  // namespace

Butterworth design_lowpass(double cutoff_hz, double rate_hz, int order, bool corrected) {
  if (!(cutoff_hz > 0) || !(rate_hz > 0) || order < 1)
    throw OptionError("low-pass: cutoff, rate and order must be positive");
  double warped_half = std::tan(kPi * cutoff_hz / rate_hz);  // tan(ω/2), ω = 2π fc/fs
  if (!(cutoff_hz < rate_hz / 2))
    throw OptionError("low-pass: cutoff " + std::to_string(cutoff_hz) + " Hz is not below the Nyquist rate " +
                      std::to_string(rate_hz / 2) + " Hz");
  if (corrected) warped_half /= std::pow(std::sqrt(2.0) - 1.0, 1.0 / (2.0 * order));
  const double Wn = 2.0 / kPi * std::atan(warped_half);  // normalised to Nyquist
  if (!(Wn < 1.0))
    throw OptionError("low-pass: cutoff " + std::to_string(cutoff_hz) +
                      " Hz corrected for two passes reaches the "
                      "Nyquist rate " +
                      std::to_string(rate_hz / 2) + " Hz; choose a lower cutoff");
  // scipy.signal.butter: buttap, lp2lp_zpk at warped = 2 fs tan(π Wn / fs)
  // with fs = 2, bilinear_zpk with fs = 2.
  const double warped = 4.0 * std::tan(kPi * Wn / 2.0);
  std::vector<Complex> poles;
  for (int m = -order + 1; m < order; m += 2) poles.push_back(-std::exp(Complex(0, kPi * m / (2.0 * order))) * warped);
  double gain = std::pow(warped, order);
  Complex denominator = 1.0;
  std::vector<Complex> digital_poles, digital_zeros(static_cast<std::size_t>(order), Complex(-1.0));
  for (const Complex& p : poles) {
    digital_poles.push_back((4.0 + p) / (4.0 - p));
    denominator *= 4.0 - p;
  }
  gain = gain / denominator.real();
  const std::vector<Complex> b = poly(digital_zeros), a = poly(digital_poles);
  Butterworth f;
  for (const Complex& c : b) f.b.push_back(gain * c.real());
  for (const Complex& c : a) f.a.push_back(c.real());
  return f;
}

std::vector<double> filtfilt(const Butterworth& f, const std::vector<double>& x) {
  const std::size_t n = x.size();
  if (n < 2) return x;
  const std::size_t padlen = std::min<std::size_t>(3 * std::max(f.a.size(), f.b.size()), n - 1);
  std::vector<double> ext;
  ext.reserve(n + 2 * padlen);
  for (std::size_t i = padlen; i >= 1; --i) ext.push_back(2 * x[0] - x[i]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= padlen; ++i) ext.push_back(2 * x[n - 1] - x[n - 1 - i]);
  const std::vector<double> zi = lfilter_zi(f);
  auto scaled = [&](double s) {
    std::vector<double> z = zi;
    for (double& v : z) v *= s;
    return z;
  };
  std::vector<double> y = lfilter(f, ext, scaled(ext.front()));
  std::reverse(y.begin(), y.end());
  y = lfilter(f, y, scaled(y.front()));
  std::reverse(y.begin(), y.end());
  return std::vector<double>(y.begin() + static_cast<std::ptrdiff_t>(padlen),
                             y.end() - static_cast<std::ptrdiff_t>(padlen));
}

std::vector<double> filtfilt_runs(const Butterworth& f, const std::vector<double>& x) {
  std::vector<double> out = x;
  std::size_t i = 0;
  while (i < x.size()) {
    if (!std::isfinite(x[i])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < x.size() && std::isfinite(x[end])) ++end;
    const std::vector<double> run(x.begin() + static_cast<std::ptrdiff_t>(i),
                                  x.begin() + static_cast<std::ptrdiff_t>(end));
    const std::vector<double> filtered = filtfilt(f, run);
    std::copy(filtered.begin(), filtered.end(), out.begin() + static_cast<std::ptrdiff_t>(i));
    i = end;
  }
  return out;
}

}  // namespace kcgmm::exporting
