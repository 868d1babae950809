// The kinematic prior ln P(c | Θ) (eq. 1, 6): one Gaussian per constraint.
#pragma once

#include <kcgmm/core/fit.hpp>

namespace kcgmm {

// Σ over joints of ln N(c_s; 0, σ_s²/w I₃) and, by type, ln N(c_h; 0, σ_a²/w) or
// ln N(c_r; 0, σ_a²/w I₃), w = constraint_weight (normalising constants
// included). With w = 0 the prior is flat and this returns 0.
double log_prior(const Model& model, const Pose& pose, double constraint_weight);

// The M-step objective for fixed responsibilities, up to terms constant in (μ, R):
//   Q(μ, R) = −½ Σ_i tr(Σ_i⁻¹ S_i(μ_i)) + ln P(c | Θ),
// S_i(μ) the weighted scatter about μ (log det Σ_i does not depend on R).
struct SufficientStatistics;
double m_step_objective(const Model& model, const SufficientStatistics& stats, const Pose& pose,
                        double constraint_weight);

}  // namespace kcgmm
