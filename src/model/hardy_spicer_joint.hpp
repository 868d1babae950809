// Hardy-Spicer (universal, 2-DOF) joint constraint, eq. 3:
//     c_h = (R_i q_ij) · (R_j q_ji),   ln P(c_h) = ln N(c_h; 0, σ_a²/w),
// zero when the head's axis stays perpendicular to the tail's. Eq. 24 is damaged
// in the text (NOTES.md); these are the direct derivatives, checked against
// finite differences in the tests. Interface: joint_constraint.hpp.
#pragma once

#include "model/joint_constraint.hpp"

namespace kcgmm::hardy_spicer_joint {

class Constraint : public JointConstraint<Constraint, 1> {
 public:
  using JointConstraint::JointConstraint;
  static constexpr JointType type = JointType::hardy_spicer;

  ConstraintVector<1> residual() const { return ConstraintVector<1>((h.R * J.q_head).dot(t.R * J.q_tail)); }
  double sigma() const { return J.sigma_axis; }
  ConstraintJacobians<1> jacobians() const {
    const Vec3 u = h.R * J.q_head, v = t.R * J.q_tail;
    return {Eigen::RowVector3d::Zero(), -(v.transpose() * h.R * so3::hat(J.q_head)), Eigen::RowVector3d::Zero(),
            -(u.transpose() * t.R * so3::hat(J.q_tail))};
  }
  // ∂c_h/∂θ_k of one side: (∂R/∂θ_k q_own) · (R_other q_other).
  EulerJacobians<1> euler_jacobians(const std::array<Mat3, 3>& dR_head, const std::array<Mat3, 3>& dR_tail) const {
    const Vec3 u = h.R * J.q_head, v = t.R * J.q_tail;
    EulerJacobians<1> E;
    for (int k = 0; k < 3; ++k) {
      E.head[k] = (dR_head[k] * J.q_head).dot(v);
      E.tail[k] = (dR_tail[k] * J.q_tail).dot(u);
    }
    return E;
  }
};

}  // namespace kcgmm::hardy_spicer_joint
