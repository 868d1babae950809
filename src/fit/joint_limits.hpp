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
// the head and tail components (R ← R exp(ω̂)): closed form for a spherical
// joint's Euler angles, central differences of the angle function for the
// others (smooth wherever e_k ≠ 0).
#pragma once

#include "model/joint_constraint.hpp"

#include <kcgmm/core/model.hpp>
#include <kcgmm/core/pose.hpp>

#include <Eigen/Core>

#include <vector>

namespace kcgmm {

// One active limit term (e_k ≠ 0) of joint J: the constraint interface of
// model/joint_constraint.hpp (whitened residual e_k/σ_lim, ∂/∂ω, no ∂/∂μ) minus the Euler Jacobian, which the paper's
// M-step (the only user of Euler angles) does not need: it ignores the limits.
class LimitConstraint {
 public:
  static constexpr int dim = 1;
  static constexpr bool kinematic = false;

  LimitConstraint(const Joint& joint, const Mat3& R_head, const Mat3& R_tail, int angle, double excess, double sigma)
      : J(joint), Rh(R_head), Rt(R_tail), k(angle), e(excess), sigma_(sigma) {}

  int head() const { return J.head; }
  int tail() const { return J.tail; }
  const Joint& joint() const { return J; }
  int angle() const { return k; }  // index into joint_angles()

  ConstraintVector<1> residual() const { return ConstraintVector<1>(e); }
  double sigma() const { return sigma_; }
  double log_density() const { return -(0.5 * (e / sigma_) * (e / sigma_)); }  // not normalised
  ConstraintJacobians<1> jacobians() const;  // ∂e_k/∂ω of head and tail; ∂/∂μ = 0
  WhitenedResidual<1> whitened() const;

 private:
  const Joint& J;
  const Mat3& Rh;
  const Mat3& Rt;
  int k;
  double e, sigma_;
};

// Signed distance of `angle` outside [lo, hi] on the circle (0 inside).
double range_excess(double angle, double lo, double hi);

// The active limit terms of one joint at rotations R_head, R_tail (none when
// sigma <= 0 or the joint has no range); fit/constraints.hpp visits them.
std::vector<LimitConstraint> limit_terms(const Joint& J, const Mat3& R_head, const Mat3& R_tail, double sigma);

// −½ Σ (e_k/σ)² over every joint angle with a range; 0 when sigma <= 0.
double joint_limit_log_prior(const Model& model, const Pose& pose, double sigma);

}  // namespace kcgmm
