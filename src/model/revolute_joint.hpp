// Revolute (hinge, 1-DOF) joint constraint, eq. 4 (the paper's "elbow", c_e):
//     c_r = R_i q_ij − R_j q_ji,   ln P(c_r) = ln N(c_r; 0, σ_a² I₃),
// zero when both segments' hinge axes coincide in the world.
#pragma once

#include <kcgmm/model.hpp>
#include <kcgmm/pose.hpp>

#include <array>

namespace kcgmm::revolute_joint {

inline Vec3 residual(const Joint& J, const ComponentState& head, const ComponentState& tail) {
  return head.R * J.q_head - tail.R * J.q_tail;
}

struct Jacobians {
  Mat3 J_c_omega_head, J_c_omega_tail;
};

inline Jacobians jacobians(const Joint& J, const ComponentState& head, const ComponentState& tail) {
  return {-head.R * so3::hat(J.q_head), tail.R * so3::hat(J.q_tail)};
}

// Column k: ∂c_r/∂θ_k of the head (sign +) or the tail (sign −), eq. 25–26.
inline Mat3 euler_jacobian(const Vec3& q, const std::array<Mat3, 3>& dR, double sign) {
  Mat3 J;
  for (int k = 0; k < 3; ++k) J.col(k) = sign * dR[k] * q;
  return J;
}

}  // namespace kcgmm::revolute_joint
