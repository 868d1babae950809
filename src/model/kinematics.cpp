#include <kcgmm/core/kinematics.hpp>

#include <cmath>

namespace kcgmm {

namespace {

// The α maximising tr(Rot(q, α)ᵀ R): with Rot = I + sin α Q + (1 − cos α) Q²,
// tr(RotᵀR) = const + B sin α − C cos α, B = tr(QᵀR), C = tr(Q²R).
double angle_about(const Vec3& q, const Mat3& R) {
  const Mat3 Q = so3::hat(q);
  const double B = (Q.transpose() * R).trace();
  const double C = (Q * Q * R).trace();
  return std::atan2(B, -C);
}

}  // namespace

Mat3 relative_rotation(const Joint& J, std::span<const double> a) {
  switch (J.type) {
    case JointType::spherical:
      return euler::to_matrix(Vec3(a[0], a[1], a[2]));
    case JointType::hardy_spicer:
      return so3::axis_angle(J.q_head, a[0]) * so3::axis_angle(J.q_tail, a[1]);
    case JointType::revolute:
      return so3::axis_angle(J.q_head, a[0]);
  }
  return Mat3::Identity();
}

JointAngles zero_angles(const Model& model) {
  JointAngles q;
  q.root_center = model.rest_centers[model.root];
  for (const auto& j : model.joints) q.angles.emplace_back(degrees_of_freedom(j.type), 0.0);
  return q;
}

Pose forward_kinematics(const Model& model, const JointAngles& q) {
  Pose pose = rest_pose(model);
  auto& root = pose.components[model.root];
  root.R = q.root_rotation;
  root.mu = q.root_center;
  for (int j : model.tree().joint_order) {
    const Joint& J = model.joints[j];
    const auto& h = pose.components[J.head];
    auto& t = pose.components[J.tail];
    t.R = h.R * relative_rotation(J, q.angles[j]);
    t.mu = h.mu + h.R * J.a_head - t.R * J.a_tail;  // c_s = 0 (eq. 2)
  }
  return pose;
}

JointAngles joint_angles(const Model& model, const Pose& pose) {
  JointAngles q;
  q.root_rotation = pose.components[model.root].R;
  q.root_center = pose.components[model.root].mu;
  q.angles.resize(model.joints.size());
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& J = model.joints[j];
    q.angles[j] = joint_angles(J, pose.components[J.head].R.transpose() * pose.components[J.tail].R);
  }
  return q;
}

std::vector<double> joint_angles(const Joint& J, const Mat3& R) {
  switch (J.type) {
    case JointType::spherical: {
      const Vec3 t = euler::from_matrix(R);
      return {t.x(), t.y(), t.z()};
    }
    case JointType::hardy_spicer: {
      // Rot(q1, α) q2 = cos α q2 + sin α (q1 × q2) for q1 ⟂ q2.
      const Vec3 v = R * J.q_tail;
      const double alpha = std::atan2(v.dot(J.q_head.cross(J.q_tail)), v.dot(J.q_tail));
      const double beta = angle_about(J.q_tail, so3::axis_angle(J.q_head, alpha).transpose() * R);
      return {alpha, beta};
    }
    case JointType::revolute:
      return {angle_about(J.q_head, R)};
  }
  return {};
}

std::vector<std::string> angle_names(const Model& model, int joint) {
  switch (model.joints[joint].type) {
    case JointType::spherical:
      return {"flexion", "abduction", "twist"};
    case JointType::hardy_spicer:
      return {"flexion", "abduction"};
    case JointType::revolute:
      return {"flexion"};
  }
  return {};
}

}  // namespace kcgmm
