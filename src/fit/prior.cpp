#include "fit/prior.hpp"

#include "fit/statistics.hpp"
#include "model/hardy_spicer_joint.hpp"
#include "model/revolute_joint.hpp"
#include "model/spherical_joint.hpp"

#include <cmath>

namespace kcgmm {

namespace {
// ln N(x; 0, σ² I_d) with σ² = sigma²/w, from ‖x‖².
double log_gaussian(double squared_norm, double sigma, double w, int d) {
  const double var = sigma * sigma / w;
  return -0.5 * squared_norm / var - 0.5 * d * std::log(2.0 * M_PI * var);
}
}  // namespace

double log_prior(const Model& model, const Pose& pose, double w) {
  if (w <= 0) return 0.0;
  double total = 0;
  for (const Joint& J : model.joints) {
    const auto& h = pose.components[J.head];
    const auto& t = pose.components[J.tail];
    total += log_gaussian(spherical_joint::residual(J, h, t).squaredNorm(), J.sigma_position, w, 3);
    if (J.type == JointType::hardy_spicer) {
      const double c = hardy_spicer_joint::residual(J, h, t);
      total += log_gaussian(c * c, J.sigma_axis, w, 1);
    } else if (J.type == JointType::revolute) {
      total += log_gaussian(revolute_joint::residual(J, h, t).squaredNorm(), J.sigma_axis, w, 3);
    }
  }
  return total;
}

double m_step_objective(const Model& model, const SufficientStatistics& stats, const Pose& pose, double w) {
  double q = 0;
  for (int i = 0; i < model.num_segments(); ++i) {
    const auto& c = pose.components[i];
    const Mat3 P = c.R * model.segments[i].lambda.cwiseInverse().asDiagonal() * c.R.transpose();
    q -= 0.5 * (P * stats.components[i].scatter_about(c.mu)).trace();
  }
  return q + log_prior(model, pose, w);
}

std::vector<JointResidual> joint_residuals(const Model& model, const Pose& pose) {
  std::vector<JointResidual> out;
  for (const Joint& J : model.joints) {
    const auto& h = pose.components[J.head];
    const auto& t = pose.components[J.tail];
    JointResidual r;
    r.position = spherical_joint::residual(J, h, t).norm();
    if (J.type == JointType::hardy_spicer) r.axis = std::abs(hardy_spicer_joint::residual(J, h, t));
    if (J.type == JointType::revolute) r.axis = revolute_joint::residual(J, h, t).norm();
    out.push_back(r);
  }
  return out;
}

}  // namespace kcgmm
