// Forward kinematics: from joint angles to a pose satisfying every constraint
// exactly, and back. Used by synthetic data, initialisation and export.
//
// Angles of each joint (radians), relative rotation R_rel = R_headᵀ R_tail:
//   spherical:     3 angles (θx, θy, θz), R_rel = Rz Ry Rx  (eq. 5's convention)
//   Hardy-Spicer:  2 angles (α about q_ij, β about q_ji),
//                  R_rel = Rot(q_ij, α) Rot(q_ji, β)  ⇒ c_h = 0
//   revolute:      1 angle  (α about q_ij), R_rel = Rot(q_ij, α) (q_ij = q_ji) ⇒ c_r = 0
// and the tail centre follows from c_s = 0: μ_j = μ_i + R_i a_ij − R_j a_ji.
#pragma once

#include <kcgmm/core/pose.hpp>

#include <span>
#include <vector>

namespace kcgmm {

struct JointAngles {
  Mat3 root_rotation = Mat3::Identity();
  Vec3 root_center = Vec3::Zero();
  std::vector<std::vector<double>> angles;  // per joint, degrees_of_freedom(type) values
};

// Zero angles, root at the model's rest centre.
JointAngles zero_angles(const Model& model);
Pose forward_kinematics(const Model& model, const JointAngles& q);
// Least-squares joint angles of a (possibly constraint-violating) pose: root from
// the root component, each joint's angles from R_headᵀ R_tail.
JointAngles joint_angles(const Model& model, const Pose& pose);
// One joint's angles from its relative rotation R_rel = R_headᵀ R_tail.
std::vector<double> joint_angles(const Joint& joint, const Mat3& relative_rotation);
// And back: R_rel of one joint's angles (degrees_of_freedom(joint.type) values).
Mat3 relative_rotation(const Joint& joint, std::span<const double> angles);
// Names of each joint's angles, for CSV headers ("flexion", "abduction", "twist").
std::vector<std::string> angle_names(const Model& model, int joint);

}  // namespace kcgmm
