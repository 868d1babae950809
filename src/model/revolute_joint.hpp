// Revolute (hinge, 1-DOF) joint constraint, eq. 4 (the paper's "elbow", c_e):
//     c_r = R_i q_ij − R_j q_ji,   ln P(c_r) = ln N(c_r; 0, σ_a²/w I₃),
// zero when both segments' hinge axes coincide in the world. Euler Jacobians
// are eq. 25–26. Interface: joint_constraint.hpp.
#pragma once

#include "model/joint_constraint.hpp"

namespace kcgmm::revolute_joint {

class Constraint : public JointConstraint<Constraint, 3> {
 public:
  using JointConstraint::JointConstraint;
  static constexpr JointType type = JointType::revolute;

  Vec3 residual() const { return h.R * J.q_head - t.R * J.q_tail; }
  double sigma() const { return J.sigma_axis; }
  ConstraintJacobians<3> jacobians() const {
    return {Mat3::Zero(), -h.R * so3::hat(J.q_head), Mat3::Zero(), t.R * so3::hat(J.q_tail)};
  }
  EulerJacobians<3> euler_jacobians(const std::array<Mat3, 3>& dR_head, const std::array<Mat3, 3>& dR_tail) const {
    return {euler_jacobian(J.q_head, dR_head, +1), euler_jacobian(J.q_tail, dR_tail, -1)};
  }
};

}  // namespace kcgmm::revolute_joint
