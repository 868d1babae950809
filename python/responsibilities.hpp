// The E-step's responsibilities per point (eq. 9), in double precision.
//
// The library's E-step (src/fit/e_step.cpp) never materialises α: it reduces the
// responsibilities to sufficient statistics on the fly, in single precision. The
// Python module hands α itself to the user (for plots, for a cross-check against
// scikit-learn), so it recomputes them here with the same formula:
//     ln p_{n,i} = ln π_i − ½ ln det(2π Σ_i) − ½ (y_n − μ_i)ᵀ Σ_i⁻¹ (y_n − μ_i),
//     Σ_i⁻¹ = R_i Λ_i⁻¹ R_iᵀ,
//     ln p(y_n) = log-sum-exp_i ln p_{n,i},   α_{n,i} = exp(ln p_{n,i} − ln p(y_n)).
// π_i is clamped below at 1e-300 exactly as the library does.
#pragma once

#include <kcgmm/core/model.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/pose.hpp>

namespace kcgmm::python {

// Writes α (N×K, row-major: point n's K responsibilities are contiguous) into
// `alpha` (N·K doubles, or null to compute the log-likelihood only) and returns
// Σ_n ln p(y_n). The per-point sums are added in point order: the result does not
// depend on `threads` (0: OpenMP's default).
double responsibilities(const Model& model, const PointSet& points, const Pose& pose, double* alpha, int threads);

}  // namespace kcgmm::python
