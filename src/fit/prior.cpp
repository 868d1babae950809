#include "fit/prior.hpp"

#include "fit/constraints.hpp"
#include "fit/statistics.hpp"

#include <cmath>

namespace kcgmm {

double log_prior(const Model& model, const Pose& pose, double w) {
  if (w <= 0) return 0.0;
  double total = 0;
  for_each_constraint(model, pose, {.weight = w}, [&](int, const auto& c) { total += c.log_density(); });
  return total;
}

double m_step_objective(const Model& model, const SufficientStatistics& stats, const Pose& pose, double w) {
  double q = 0;
  for (int i = 0; i < model.num_segments(); ++i) {
    const auto& c = pose.components[i];
    q -= 0.5 * (precision(model.segments[i], c) * stats.components[i].scatter_about(c.mu)).trace();
  }
  return q + log_prior(model, pose, w);
}

std::vector<JointResidual> joint_residuals(const Model& model, const Pose& pose) {
  std::vector<JointResidual> out(model.joints.size());
  // The norms do not depend on the weight: any w > 0 visits every constraint.
  for_each_constraint(model, pose, {.weight = 1}, [&](int j, const auto& c) {
    using C = std::decay_t<decltype(c)>;
    if constexpr (C::dim == 1) {
      out[j].axis = std::abs(c.residual()[0]);
    } else if constexpr (std::is_same_v<C, spherical_joint::Constraint>) {
      out[j].position = c.residual().norm();
    } else {
      out[j].axis = c.residual().norm();
    }
  });
  return out;
}

}  // namespace kcgmm
