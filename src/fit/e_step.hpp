// The E-step (eq. 9) fused with the reduction to sufficient statistics.
#pragma once

#include "fit/outlier.hpp"
#include "fit/statistics.hpp"

#include <kcgmm/core/model.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/pose.hpp>

#include <vector>

namespace kcgmm {

// One component in the float form the E-step's inner loop (and the quality
// pass, track/quality.cpp) needs.
struct ComponentTerms {
  float mx, my, mz;                    // μ relative to the frame's reference point
  float p00, p01, p02, p11, p12, p22;  // Σ⁻¹ = R Λ⁻¹ Rᵀ (symmetric)
  float log_norm;                      // ln((1 − w) π) − ½ ln det(2π Σ)
};

// Every component's terms, means relative to `ref`; log_inlier = ln(1 − w)
// (0 without an outlier component).
std::vector<ComponentTerms> component_terms(const Model& model, const Pose& pose, const Vec3& ref, double log_inlier);

// Responsibilities α_{n,i} ∝ π_i N(y_n | μ_i, R_i Λ_i R_iᵀ), normalised over i with
// log-sum-exp, accumulated into statistics; also the data log-likelihood.
// Single-precision arithmetic per (point, component), double accumulators per
// block, blocks reduced in a fixed order: the result does not depend on `threads`.
// With `outlier` on, each point's sum gains the term w/V and every π_i is
// scaled by (1 − w) (outlier.hpp); the outlier's responsibility sum is
// returned in outlier_N and the log-likelihood is that of the whole mixture.
SufficientStatistics e_step(const Model& model, const PointSet& points, const Pose& pose, int threads = 0,
                            const OutlierComponent& outlier = {});

}  // namespace kcgmm
