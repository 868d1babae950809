// Summary statistics of error samples (paper, section 4: mean absolute, RMS,
// median, mode, 95th percentile). Definitions in include/kcgmm/core/eval.hpp.
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/eval.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace kcgmm {

namespace {

void require_finite(const std::vector<double>& values, const char* what) {
  for (double v : values)
    if (!std::isfinite(v)) throw Error(std::string(what) + ": non-finite value in the sample");
}

// Linear interpolation between closest ranks of an ascending sample.
double sorted_percentile(const std::vector<double>& sorted, double q) {
  const double h = static_cast<double>(sorted.size() - 1) * q / 100.0;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

double sorted_mode(const std::vector<double>& sorted) {
  constexpr int kMinBins = 10, kMaxBins = 200;
  const double lo = sorted.front();
  const double range = sorted.back() - lo;
  if (range <= 0) return lo;
  const double n = static_cast<double>(sorted.size());
  const double iqr = sorted_percentile(sorted, 75) - sorted_percentile(sorted, 25);
  const double freedman_diaconis = 2.0 * iqr / std::cbrt(n);
  const double width = std::clamp(freedman_diaconis, range / kMaxBins, range / kMinBins);
  // The clamp bounds the count; the min() guards against rounding in range/width.
  const int bins = std::clamp(static_cast<int>(std::ceil(range / width)), 1, kMaxBins);
  std::vector<std::size_t> counts(static_cast<std::size_t>(bins), 0);
  for (double v : sorted) {
    const int k = std::min(static_cast<int>(std::floor((v - lo) / width)), bins - 1);
    ++counts[static_cast<std::size_t>(k)];
  }
  // max_element returns the first of equal maxima: ties go to the lowest bin.
  const auto tallest = std::max_element(counts.begin(), counts.end()) - counts.begin();
  return lo + (static_cast<double>(tallest) + 0.5) * width;
}

}  // namespace

double percentile(std::vector<double> values, double q) {
  if (values.empty()) throw Error("percentile: empty sample");
  if (!(q >= 0 && q <= 100)) throw Error("percentile: q = " + std::to_string(q) + " is outside [0, 100]");
  require_finite(values, "percentile");
  std::sort(values.begin(), values.end());
  return sorted_percentile(values, q);
}

double histogram_mode(const std::vector<double>& values) {
  if (values.empty()) throw Error("histogram_mode: empty sample");
  require_finite(values, "histogram_mode");
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  return sorted_mode(sorted);
}

Statistics summarize(std::vector<double> values) {
  Statistics s;
  if (values.empty()) return s;
  require_finite(values, "summarize");
  std::sort(values.begin(), values.end());
  double sum_abs = 0, sum_sq = 0;
  for (double v : values) {
    sum_abs += std::abs(v);
    sum_sq += v * v;
  }
  const double n = static_cast<double>(values.size());
  s.count = values.size();
  s.mean = sum_abs / n;
  s.rms = std::sqrt(sum_sq / n);
  s.median = sorted_percentile(values, 50);
  s.p95 = sorted_percentile(values, 95);
  s.max = values.back();
  s.mode = sorted_mode(values);
  return s;
}

}  // namespace kcgmm
