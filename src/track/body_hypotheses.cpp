// Front/back and left/right look-alikes of a body pose (body_hypotheses.hpp).
#include "track/body_hypotheses.hpp"

#include <algorithm>

#include <Eigen/Geometry>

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
    int partner = model.joint_index(swap_side(model.joints[j].name));
    if (partner < 0) partner = j;
    q.angles[j] = joint_angles(model.joints[j], M * relative(partner) * M);
  }
  Pose out = forward_kinematics(model, q);
  for (int i = 0; i < model.num_segments(); ++i) out.components[i].pi = pose.components[i].pi;
  return out;
}

std::vector<int> hinges_below(const Model& model, int joint) {
  std::vector<int> out;
  for (int k : model.tree().child_joints[model.joints[joint].tail])
    if (model.joints[k].type != JointType::spherical) out.push_back(k);
  return out;
}

std::vector<int> hinged_below(const Model& model, int joint) {
  std::vector<int> out;
  for (int k : hinges_below(model, joint)) out.push_back(model.joints[k].tail);
  return out;
}

std::vector<int> twistable_joints(const Model& model) {
  std::vector<int> out;
  for (int j = 0; j < model.num_joints(); ++j)  // a long axis from the joint to the centre, a hinge below
    if (model.joints[j].a_tail.norm() > 0 && !hinged_below(model, j).empty()) out.push_back(j);
  return out;
}

namespace {

// Joint `joint`'s tail and its descendants: parents come before children in segment_order.
std::vector<bool> below(const Model& model, int joint) {
  const KinematicTree& tree = model.tree();
  const int tail = model.joints[joint].tail;
  std::vector<bool> moved(model.num_segments(), false);
  for (int i : tree.segment_order) moved[i] = i == tail || (tree.parent[i] >= 0 && moved[tree.parent[i]]);
  return moved;
}

// The pose with the segments below `joint` turned by W about `pivot`.
Pose turned_below(const Model& model, const Pose& pose, int joint, const Mat3& W, const Vec3& pivot) {
  const std::vector<bool> moved = below(model, joint);
  Pose out = pose;
  for (int i = 0; i < model.num_segments(); ++i)
    if (moved[i]) {
      out.components[i].mu = W * (pose.components[i].mu - pivot) + pivot;
      out.components[i].R = W * pose.components[i].R;
    }
  return out;
}

}  // namespace

Pose twisted_limb(const Model& model, const Pose& pose, int joint, double angle) {
  const Joint& J = model.joints[joint];
  const Vec3 axis = (pose.components[J.tail].R * -J.a_tail).normalized();
  return turned_below(model, pose, joint, so3::axis_angle(axis, angle), joint_position(model, pose, joint));
}

Pose aimed_limb(const Model& model, const Pose& pose, int joint, const Vec3& target) {
  const Vec3 pivot = joint_position(model, pose, joint);
  const std::vector<bool> moved = below(model, joint);
  Vec3 end = pivot;
  for (int i = 0; i < model.num_segments(); ++i)
    if (moved[i] && (pose.components[i].mu - pivot).norm() > (end - pivot).norm()) end = pose.components[i].mu;
  const Vec3 from = end - pivot, to = target - pivot;
  if (from.norm() < 1e-9 || to.norm() < 1e-9) return pose;
  const Mat3 W = Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
  return turned_below(model, pose, joint, W, pivot);
}

namespace {

// `pose` with joint `joint`'s angles a replaced by change(J, a): the tail at
// the new angles, the segments below it following rigidly.
template <class Change>
Pose with_joint_angles(const Model& model, const Pose& pose, int joint, Change change) {
  const Joint& J = model.joints[joint];
  const Mat3& Rh = pose.components[J.head].R;
  const Mat3& Rt = pose.components[J.tail].R;
  std::vector<double> a = joint_angles(J, Rh.transpose() * Rt);
  change(J, a);
  const Mat3 W = Rh * relative_rotation(J, a) * Rt.transpose();
  return turned_below(model, pose, joint, W, joint_position(model, pose, joint));
}

}  // namespace

Pose joint_into_range(const Model& model, const Pose& pose, int joint) {
  return with_joint_angles(model, pose, joint, [](const Joint& J, std::vector<double>& a) {
    for (std::size_t d = 0; d < J.range.size() && d < a.size(); ++d)
      a[d] = std::clamp(a[d], J.range[d][0], J.range[d][1]);
  });
}

Pose hinge_straightened(const Model& model, const Pose& pose, int joint) {
  return with_joint_angles(model, pose, joint, [](const Joint& J, std::vector<double>& a) {
    for (std::size_t d = 0; d < a.size(); ++d)
      a[d] = d < J.range.size() ? std::clamp(0.0, J.range[d][0], J.range[d][1]) : 0.0;
  });
}

std::vector<int> segments_below(const Model& model, int joint) {
  const std::vector<bool> moved = below(model, joint);
  std::vector<int> out;
  for (int i = 0; i < model.num_segments(); ++i)
    if (moved[i]) out.push_back(i);
  return out;
}

}  // namespace kcgmm::detail
