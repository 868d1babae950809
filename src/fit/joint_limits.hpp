// Soft joint range-of-motion limits: a prior term beyond the paper.
//
// Each joint angle θ_k (kinematics.hpp's joint_angles of R_headᵀ R_tail) with a
// range [lo_k, hi_k] in the model contributes
//     ln P_lim = −½ (e_k / σ_lim)²,   e_k = the signed angular distance from θ_k
// to the nearest end of its range (0 inside it; angles compared on the circle,
// so a range such as [−170°, 60°] is left only through its ends). Flat inside
// the range, Gaussian outside: it changes nothing for a pose within range and
// stops a limb from folding into the torso or a thumb from twisting half a turn,
// configurations that explain the voxels as well as the true one. It is not
// normalised (an improper prior), which EM does not need.
//
// For the Levenberg–Marquardt M-step each active term is a residual
// r = e_k / σ_lim with its Jacobian with respect to the rotation increments ω of
// the head and tail components (R ← R exp(ω̂)), by central differences of the
// angle function (smooth wherever e_k ≠ 0).
#pragma once

#include <kcgmm/model.hpp>
#include <kcgmm/pose.hpp>

#include <Eigen/Core>

#include <vector>

namespace kcgmm {

struct LimitResidual {
  int joint = -1, head = -1, tail = -1;
  double r = 0;                           // e_k / σ_lim
  Eigen::Matrix<double, 1, 3> J_head, J_tail;  // ∂r/∂ω_head, ∂r/∂ω_tail
};

// Signed distance of `angle` outside [lo, hi] on the circle (0 inside).
double range_excess(double angle, double lo, double hi);

// −½ Σ (e_k/σ)² over every joint angle with a range; 0 when sigma <= 0.
double joint_limit_log_prior(const Model& model, const Pose& pose, double sigma);

// The active terms (e_k ≠ 0) with their Jacobians; none when sigma <= 0.
std::vector<LimitResidual> joint_limit_residuals(const Model& model, const Pose& pose, double sigma);

}  // namespace kcgmm
