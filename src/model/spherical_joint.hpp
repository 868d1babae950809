// Spherical (3-DOF) joint constraint, eq. 2:
//     c_s = μ_i + R_i a_ij − (μ_j + R_j a_ji),   ln P(c_s) = ln N(c_s; 0, σ_s²/w I₃).
// Every joint has it; Hardy-Spicer and revolute joints add an axis constraint.
// Euler Jacobians are the paper's eq. 22–23. Interface: joint_constraint.hpp.
#pragma once

#include "model/joint_constraint.hpp"

namespace kcgmm::spherical_joint {

class Constraint : public JointConstraint<Constraint, 3> {
 public:
  using JointConstraint::JointConstraint;
  static constexpr JointType type = JointType::spherical;

  Vec3 residual() const { return h.mu + h.R * J.a_head - (t.mu + t.R * J.a_tail); }
  double sigma() const { return J.sigma_position; }
  ConstraintJacobians<3> jacobians() const {
    return {Mat3::Identity(), -h.R * so3::hat(J.a_head), -Mat3::Identity(), t.R * so3::hat(J.a_tail)};
  }
  EulerJacobians<3> euler_jacobians(const std::array<Mat3, 3>& dR_head, const std::array<Mat3, 3>& dR_tail) const {
    return {euler_jacobian(J.a_head, dR_head, +1), euler_jacobian(J.a_tail, dR_tail, -1)};
  }
};

}  // namespace kcgmm::spherical_joint
