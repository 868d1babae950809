// Front/back and left/right look-alikes of a body pose (body_hypotheses.hpp).
#include "track/body_hypotheses.hpp"

namespace kcgmm::detail {

Pose turned_about_vertical(const Pose& pose, int root, double angle) {
  Pose out = pose;
  const Mat3 Rz = so3::axis_angle(Vec3::UnitZ(), angle);
  const Vec3 c = pose.components[root].mu;
  for (auto& s : out.components) {
    s.mu = Rz * (s.mu - c) + c;
    s.R = Rz * s.R;
  }
  return out;
}

Pose swapped_limbs(const Model& model, const Pose& pose) {
  const Mat3 M = Vec3(-1, 1, 1).asDiagonal();
  JointAngles q = joint_angles(model, pose);
  const auto relative = [&](int j) {
    const Joint& J = model.joints[j];
    return Mat3(pose.components[J.head].R.transpose() * pose.components[J.tail].R);
  };
  for (int j = 0; j < model.num_joints(); ++j) {
    const std::string& name = model.joints[j].name;
    int partner = j;
    if (name.rfind("left_", 0) == 0) partner = model.joint_index("right_" + name.substr(5));
    if (name.rfind("right_", 0) == 0) partner = model.joint_index("left_" + name.substr(6));
    if (partner < 0) partner = j;
    q.angles[j] = joint_angles(model.joints[j], M * relative(partner) * M);
  }
  Pose out = forward_kinematics(model, q);
  for (int i = 0; i < model.num_segments(); ++i) out.components[i].pi = pose.components[i].pi;
  return out;
}

}  // namespace kcgmm::detail
