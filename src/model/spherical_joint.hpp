// Spherical (3-DOF) joint constraint, eq. 2:
//     c_s = μ_i + R_i a_ij − (μ_j + R_j a_ji),   ln P(c_s) = ln N(c_s; 0, σ_s² I₃).
// Jacobians are for right perturbations R ← R exp(ω̂): ∂(R a)/∂ω = −R â.
// Euler Jacobians (the paper's eq. 22–23) take ∂R/∂θ_k from euler::derivatives.
#pragma once

#include <kcgmm/model.hpp>
#include <kcgmm/pose.hpp>

#include <array>

namespace kcgmm::spherical_joint {

inline Vec3 residual(const Joint& J, const ComponentState& head, const ComponentState& tail) {
  return head.mu + head.R * J.a_head - (tail.mu + tail.R * J.a_tail);
}

struct Jacobians {
  Mat3 J_c_mu_head, J_c_omega_head, J_c_mu_tail, J_c_omega_tail;
};

inline Jacobians jacobians(const Joint& J, const ComponentState& head, const ComponentState& tail) {
  return {Mat3::Identity(), -head.R * so3::hat(J.a_head), -Mat3::Identity(), tail.R * so3::hat(J.a_tail)};
}

// Column k: ∂c_s/∂θ_k of the head (sign +) or of the tail (sign −).
inline Mat3 euler_jacobian(const Vec3& anchor, const std::array<Mat3, 3>& dR, double sign) {
  Mat3 J;
  for (int k = 0; k < 3; ++k) J.col(k) = sign * dR[k] * anchor;
  return J;
}

}  // namespace kcgmm::spherical_joint
