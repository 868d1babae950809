// A pose: the state of every component, what EM estimates.
#pragma once

#include <kcgmm/core/model.hpp>

#include <map>
#include <string>
#include <vector>

namespace kcgmm {

struct ComponentState {
  Vec3 mu = Vec3::Zero();     // μ_i, the component centre (m)
  Mat3 R = Mat3::Identity();  // R_i, orientation in the world frame
  double pi = 1.0;            // π_i, mixing weight
};

struct Pose {
  std::vector<ComponentState> components;  // index-aligned with Model::segments
};

// Σ_i⁻¹ = R_i Λ_i⁻¹ R_iᵀ, the precision of segment i's Gaussian at its state (eq. 5).
Mat3 precision(const Segment& segment, const ComponentState& state);
// ln det(2π Σ_i) = ln Π Λ_i + 3 ln 2π (independent of R_i): the normaliser of eq. 5's density.
double log_det_covariance(const Segment& segment);

// The model in its rest pose, moved rigidly by (R, t): x_world = R x_model + t.
// Mixing weights proportional to segment volumes.
Pose rest_pose(const Model& model, const Mat3& R = Mat3::Identity(), const Vec3& t = Vec3::Zero());

// A joint's position: the midpoint of its two ends μ_i + R_i a_ij and
// μ_j + R_j a_ji (they coincide when c_s = 0).
Vec3 joint_position(const Model& model, const Pose& pose, int joint);
Vec3 site_position(const Model& model, const Pose& pose, int site);
// Every joint and site by name: what the poses file and eval use.
std::map<std::string, Vec3> named_points(const Model& model, const Pose& pose);

}  // namespace kcgmm
