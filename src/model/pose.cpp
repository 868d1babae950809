#include <kcgmm/core/pose.hpp>

#include <cmath>

namespace kcgmm {

Mat3 precision(const Segment& segment, const ComponentState& state) {
  return state.R * segment.lambda.cwiseInverse().asDiagonal() * state.R.transpose();
}

double log_det_covariance(const Segment& segment) {
  return std::log(segment.lambda.prod()) + 3.0 * std::log(2.0 * M_PI);
}

Pose rest_pose(const Model& model, const Mat3& R, const Vec3& t) {
  Pose pose;
  pose.components.resize(model.segments.size());
  double total = 0;
  for (const auto& s : model.segments) total += s.shape.volume();
  for (int i = 0; i < model.num_segments(); ++i) {
    auto& c = pose.components[i];
    c.mu = R * model.rest_centers[i] + t;
    c.R = R;
    c.pi = model.segments[i].shape.volume() / total;
  }
  return pose;
}

Vec3 joint_position(const Model& model, const Pose& pose, int j) {
  const Joint& J = model.joints[j];
  const auto& h = pose.components[J.head];
  const auto& t = pose.components[J.tail];
  return 0.5 * ((h.mu + h.R * J.a_head) + (t.mu + t.R * J.a_tail));
}

Vec3 site_position(const Model& model, const Pose& pose, int s) {
  const Site& S = model.sites[s];
  const auto& c = pose.components[S.segment];
  return c.mu + c.R * S.offset;
}

std::map<std::string, Vec3> named_points(const Model& model, const Pose& pose) {
  std::map<std::string, Vec3> points;
  for (int j = 0; j < model.num_joints(); ++j) points[model.joints[j].name] = joint_position(model, pose, j);
  for (int s = 0; s < static_cast<int>(model.sites.size()); ++s)
    points[model.sites[s].name] = site_position(model, pose, s);
  return points;
}

}  // namespace kcgmm
