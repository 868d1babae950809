#include "responsibilities.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace kcgmm::python {

namespace {

struct ComponentTerms {
  Vec3 mu;
  Mat3 precision;   // Σ⁻¹ = R Λ⁻¹ Rᵀ
  double log_norm;  // ln π − ½ ln det(2π Σ)
};

}  // namespace

double responsibilities(const Model& model, const PointSet& points, const Pose& pose, double* alpha, int threads) {
  const int K = model.num_segments();
  std::vector<ComponentTerms> comp(K);
  for (int i = 0; i < K; ++i) {
    const ComponentState& c = pose.components[i];
    comp[i].mu = c.mu;
    comp[i].precision = precision(model.segments[i], c);
    const double log_det = log_det_covariance(model.segments[i]);
    comp[i].log_norm = std::log(std::max(c.pi, 1e-300)) - 0.5 * log_det;
  }
  const std::ptrdiff_t N = static_cast<std::ptrdiff_t>(points.size());
  std::vector<double> point_log_likelihood(static_cast<std::size_t>(N));
  const int nthreads = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel num_threads(nthreads) if (N > 4096)
  {
    std::vector<double> log_p(K);
#pragma omp for schedule(static)
    for (std::ptrdiff_t n = 0; n < N; ++n) {
      const Vec3 y(points.x[n], points.y[n], points.z[n]);
      double top = -std::numeric_limits<double>::infinity();
      for (int i = 0; i < K; ++i) {
        const Vec3 d = y - comp[i].mu;
        log_p[i] = comp[i].log_norm - 0.5 * d.dot(comp[i].precision * d);
        top = std::max(top, log_p[i]);
      }
      double sum = 0;
      for (int i = 0; i < K; ++i) sum += std::exp(log_p[i] - top);
      const double log_total = top + std::log(sum);
      point_log_likelihood[n] = log_total;
      if (alpha) {
        double* row = alpha + n * K;
        for (int i = 0; i < K; ++i) row[i] = std::exp(log_p[i] - log_total);
      }
    }
  }
  double total = 0;
  for (const double l : point_log_likelihood) total += l;
  return total;
}

}  // namespace kcgmm::python
