// Fitting one frame: EM for the kinematically constrained Gaussian mixture.
//
// The objective is the penalised log-likelihood of eq. 6/8,
//     F(Θ) = Σ_n ln Σ_i π_i N(y_n | μ_i, R_i Λ_i R_iᵀ) + Σ_joints ln P(c | Θ),
// where each joint contributes ln N(c_s; 0, σ_s² I₃) and, by type,
// ln N(c_h; 0, σ_a²) or ln N(c_r; 0, σ_a² I₃) (normalising constants included).
//
// E-step (eq. 9): responsibilities α_{n,i}, computed with log-sum-exp in single
// precision and immediately reduced to per-component sufficient statistics
// N_i = Σ_n α_{n,i},  s_i = Σ_n α_{n,i} y_n,  S_i = Σ_n α_{n,i} y_n y_nᵀ
// (double accumulators, fixed reduction order: identical at any thread count).
// Every M-step works from those statistics alone, so its cost is O(K), not O(NK).
//
// M-steps:
//  * MStep::paper — π by eq. 12; all means at once from the sparse SPD system of
//    eq. 16 (NOTES.md's reading); orientations by gradient ascent on the Euler
//    angles (eq. 17–26), with a backtracking step so the objective never falls.
//  * MStep::gauss_newton (default) — π by eq. 12, then Levenberg–Marquardt over all
//    means and rotations jointly, rotations updated on SO(3) (R ← R exp(ω̂)). The
//    M-step objective is an exact sum of squares of the statistics:
//    tr(Σ_i⁻¹ S_i(μ_i)) = Σ_k ‖Λ^{-½} R_iᵀ l_k‖² + N_i ‖Λ^{-½} R_iᵀ (ȳ_i − μ_i)‖²
//    with C_i = Σ_k l_k l_kᵀ the centred scatter; plus the whitened constraints.
#pragma once

#include <kcgmm/core/model.hpp>
#include <kcgmm/core/points.hpp>
#include <kcgmm/core/pose.hpp>
#include <kcgmm/core/poses.hpp>  // JointResidual

#include <string>
#include <vector>

namespace kcgmm {

enum class MStep { paper, gauss_newton };
const char* to_string(MStep m);
// "paper" or "default"/"gauss-newton"; throws OptionError otherwise.
MStep parse_m_step(const std::string& name);

// Acceleration of the EM fixed-point iteration (beyond the paper).
enum class Acceleration { none, squarem };
const char* to_string(Acceleration a);
// "none" or "squarem"; throws OptionError otherwise.
Acceleration parse_acceleration(const std::string& name);

struct EmOptions {
  MStep m_step = MStep::gauss_newton;
  int max_iterations = 100;  // EM iterations per frame
  // Converged when one EM step changes F by |F_k − F_{k−1}| ≤ tolerance · |F_k|.
  double tolerance = 1e-7;
  // Also converged when one EM step moves every segment (its centre and the
  // ends of its principal axes at one standard deviation) by less than
  // parameter_tolerance voxels (the points' voxel_size; metres when the points
  // are not a grid). 0: off, the objective test alone.
  double parameter_tolerance = 0;
  // SQUAREM (Varadhan & Roland 2008, scheme S3, with the step-length cap of
  // their R package): after two EM steps θ1 = M(θ0), θ2 = M(θ1), the centres
  // and rotations jump to θ0 + 2a r + a² v (r = θ1 − θ0, v = θ2 − 2θ1 + θ0,
  // a = min(cap, ‖r‖/‖v‖), rotations in the tangent space at θ0, scaled by
  // each segment's length), then one stabilising EM step; that point is kept
  // only when F there is not below F(θ2), else θ2: F never decreases. The cap
  // starts at 1 (plain EM) and grows 4× whenever reached and kept. The
  // convergence tests judge the plain EM steps, as without acceleration.
  // Default M-step only; MStep::paper stays the paper's plain EM. Off by
  // default: it cuts the E-steps per frame by a third on the body clips, but
  // moves the tracks onto other optima (docs/measurements.md, Speed).
  Acceleration acceleration = Acceleration::none;
  // Multiplies every joint's constraint precision; 0 turns the model into an
  // ordinary Gaussian mixture with fixed shapes.
  double constraint_weight = 1.0;
  bool update_weights = true;  // π by eq. 12; false keeps the start's π
  int threads = 0;             // 0: all hardware threads
  // Paper M-step: gradient-ascent steps on θ per EM iteration (eq. 17).
  int paper_orientation_steps = 20;
  // Default M-step: Levenberg–Marquardt iterations per EM iteration.
  int gauss_newton_steps = 5;
  // Soft joint range-of-motion limits (beyond the paper; src/fit/joint_limits.hpp):
  // every joint angle outside the model's range_deg adds −½ (excess/σ)² to F,
  // σ = joint_limit_sigma (radians). 0 turns them off. Used by the default
  // M-step only: with MStep::paper the objective is the paper's (no limits);
  // off with constraint_weight 0 (a plain mixture).
  double joint_limit_sigma = 0.035;  // about 2°
  // Temporal prior (beyond the paper): each component centre is pulled toward
  // where the fit started (in tracking, the previous frame's estimate) by
  // −½ ‖μ_i − μ_i^start‖² / σ_t², σ_t = temporal_sigma (m): a random-walk prior
  // on the motion between frames. 0 turns it off. Default M-step only.
  double temporal_sigma = 0;
  // Outlier component (beyond the paper; src/fit/outlier.hpp): a uniform
  // density over the frame's occupied box with weight w = outlier_weight, so
  // that ghost volumes and clutter are explained by it rather than by a
  // segment. 0 turns it off. With estimate_outlier_weight, w is estimated by EM
  // (its π by eq. 12) starting from outlier_weight each frame; otherwise it is
  // fixed. With MStep::paper the outlier is off unless outlier_with_paper_m_step
  // (the paper's objective stays the paper's unless asked explicitly).
  double outlier_weight = 0;
  bool estimate_outlier_weight = false;
  bool outlier_with_paper_m_step = false;
  // The σ in effect (joint_limit_sigma; 0 for the paper's M-step and for a
  // plain mixture, constraint_weight 0).
  double effective_joint_limit_sigma() const {
    return m_step == MStep::gauss_newton && constraint_weight > 0 ? joint_limit_sigma : 0.0;
  }
  // The outlier weight the fit starts from (0: off; 0 for the paper's M-step
  // unless outlier_with_paper_m_step).
  double effective_outlier_weight() const {
    return m_step == MStep::paper && !outlier_with_paper_m_step ? 0.0 : outlier_weight;
  }
  // The acceleration in effect (none for the paper's M-step).
  Acceleration effective_acceleration() const {
    return m_step == MStep::gauss_newton ? acceleration : Acceleration::none;
  }

  // Empty when valid, else the reason (names the field).
  std::string validate() const;
};

struct EmReport {
  int iterations = 0;     // EM steps (M-steps) taken
  int e_steps = 0;        // E-steps evaluated (the cost: EM steps + SQUAREM jumps tried)
  int accelerations = 0;  // SQUAREM jumps kept
  bool converged = false;
  double objective = 0;                   // F at the returned pose
  double log_likelihood = 0;              // its data part
  double log_prior = 0;                   // its constraint part
  double outlier_weight = 0;              // w at the returned pose (estimated or fixed; 0: off)
  double outlier_volume = 0;              // V (m³) of the outlier's uniform density (0: off)
  double outlier_share = 0;               // Σ_n α_{n,0} / N: the points the outlier explains
  std::vector<double> objective_history;  // F after each iteration (F_0 first)
  std::vector<JointResidual> residuals;   // per joint at the returned pose
  std::vector<std::string> warnings;
  double seconds = 0;
};

struct ObjectiveTerms {
  double log_likelihood = 0;
  double log_prior = 0;
  double total() const { return log_likelihood + log_prior; }
};

// The penalised log-likelihood of eq. 6/8 at `pose` (any caller may evaluate
// it); log_prior includes the joint-limit term when joint_limit_sigma > 0.
ObjectiveTerms penalized_log_likelihood(const Model& model, const PointSet& points, const Pose& pose,
                                        double constraint_weight = 1.0, int threads = 0, double joint_limit_sigma = 0);

std::vector<JointResidual> joint_residuals(const Model& model, const Pose& pose);

// EM from `pose` (in: the start; out: the estimate). Throws OptionError for
// invalid options, for a model whose stored tree is not its joints' (Model::tree)
// and, with the default M-step, for joints that are not a forest; InputError for
// non-finite points; an empty point set returns the start unchanged with a warning.
EmReport fit(const Model& model, const PointSet& points, Pose& pose, const EmOptions& options = {});

}  // namespace kcgmm
