// Hardy-Spicer (universal, 2-DOF) joint constraint, eq. 3:
//     c_h = (R_i q_ij) · (R_j q_ji),   ln P(c_h) = ln N(c_h; 0, σ_a²),
// zero when the head's axis stays perpendicular to the tail's. Eq. 24 is damaged
// in the text (NOTES.md); these are the direct derivatives, checked against
// finite differences in the tests.
#pragma once

#include <kcgmm/model.hpp>
#include <kcgmm/pose.hpp>

#include <array>

namespace kcgmm::hardy_spicer_joint {

inline double residual(const Joint& J, const ComponentState& head, const ComponentState& tail) {
  return (head.R * J.q_head).dot(tail.R * J.q_tail);
}

struct Jacobians {
  Eigen::RowVector3d J_c_omega_head, J_c_omega_tail;
};

inline Jacobians jacobians(const Joint& J, const ComponentState& head, const ComponentState& tail) {
  const Vec3 u = head.R * J.q_head, v = tail.R * J.q_tail;
  return {-(v.transpose() * head.R * so3::hat(J.q_head)), -(u.transpose() * tail.R * so3::hat(J.q_tail))};
}

// ∂c_h/∂θ_k of one side: (∂R/∂θ_k q_own) · (R_other q_other).
inline Eigen::RowVector3d euler_jacobian(const Vec3& q_own, const std::array<Mat3, 3>& dR, const Vec3& other_axis_world) {
  Eigen::RowVector3d g;
  for (int k = 0; k < 3; ++k) g[k] = (dR[k] * q_own).dot(other_axis_world);
  return g;
}

}  // namespace kcgmm::hardy_spicer_joint
