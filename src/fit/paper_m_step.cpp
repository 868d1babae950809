// The paper's M-step (sec. 3.2–3.3): π by eq. 12, μ by eq. 16, θ by gradient
// ascent (eq. 17) on the gradient of eq. 18–26, all from sufficient statistics.
#include "fit/constraints.hpp"
#include "fit/m_steps.hpp"
#include "fit/prior.hpp"

namespace kcgmm {

Eigen::VectorXd orientation_gradient(const Model& model, const SufficientStatistics& stats, const Pose& pose,
                                     double w) {
  const int K = model.num_segments();
  Eigen::VectorXd g = Eigen::VectorXd::Zero(3 * K);
  std::vector<std::array<Mat3, 3>> dR(K);
  for (int i = 0; i < K; ++i) {
    const auto& c = pose.components[i];
    dR[i] = euler::derivatives(euler::from_matrix(c.R));
    // Eq. 19–20 summed over voxels: −½ ∂/∂θ_k tr(R Λ⁻¹ Rᵀ M) = −tr(∂R_k Λ⁻¹ Rᵀ M),
    // M = Σ_n α (y_n − μ_i)(y_n − μ_i)ᵀ.
    const Mat3 M = stats.components[i].scatter_about(c.mu);
    const Mat3 B = model.segments[i].lambda.cwiseInverse().asDiagonal() * c.R.transpose() * M;
    for (int k = 0; k < 3; ++k) g[3 * i + k] -= (dR[i][k] * B).trace();
  }
  if (w <= 0) return g;
  // Eq. 21: ∇ ln N(c; 0, Σ) = −(∂c/∂θ)ᵀ Σ⁻¹ c, per constraint (eq. 22–26).
  for_each_constraint(model, pose, {.weight = w}, [&](int, const auto& c) {
    if constexpr (std::decay_t<decltype(c)>::kinematic) {
      const auto E = c.euler_jacobians(dR[c.head()], dR[c.tail()]);
      const auto Pc = (c.information() * c.residual()).eval();
      g.segment<3>(3 * c.head()) -= E.head.transpose() * Pc;
      g.segment<3>(3 * c.tail()) -= E.tail.transpose() * Pc;
    }
  });
  return g;
}

namespace {
Pose with_angles(const Pose& pose, const Eigen::VectorXd& theta) {
  Pose p = pose;
  for (std::size_t i = 0; i < p.components.size(); ++i) p.components[i].R = euler::to_matrix(theta.segment<3>(3 * i));
  return p;
}
}  // namespace

void paper_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options,
                  EmWorkspace& workspace) {
  workspace.check(model);
  const double w = options.constraint_weight;
  if (options.update_weights) update_weights(stats, pose);
  solve_means(model, stats, pose, w, workspace.means);  // eq. 16

  const int K = model.num_segments();
  Eigen::VectorXd theta(3 * K);
  for (int i = 0; i < K; ++i) theta.segment<3>(3 * i) = euler::from_matrix(pose.components[i].R);
  double q = m_step_objective(model, stats, pose, w);
  // Initial step: the inverse of the data term's curvature scale, max_i N_i λ_max/λ_min
  // (the constraints' curvature is left to the backtracking). Each step first
  // doubles the last accepted length, then halves it until the Armijo test holds.
  double curvature = 1e-12;
  for (int i = 0; i < K; ++i)
    curvature = std::max(
        curvature, stats.components[i].N * model.segments[i].lambda.maxCoeff() / model.segments[i].lambda.minCoeff());
  double alpha = 1.0 / curvature;
  for (int step = 0; step < options.paper_orientation_steps; ++step) {
    const Eigen::VectorXd g = orientation_gradient(model, stats, with_angles(pose, theta), w);
    const double g2 = g.squaredNorm();
    if (!(g2 > 0) || !std::isfinite(g2)) break;
    bool accepted = false;
    alpha *= 2.0;
    for (int tries = 0; tries < 40; ++tries) {
      const Eigen::VectorXd trial = theta + alpha * g;  // eq. 17
      const double q_trial = m_step_objective(model, stats, with_angles(pose, trial), w);
      if (q_trial >= q + 1e-4 * alpha * g2) {
        theta = trial;
        q = q_trial;
        accepted = true;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted) break;
  }
  pose = with_angles(pose, theta);
}

void paper_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options) {
  EmWorkspace workspace(model);
  paper_m_step(model, stats, pose, options, workspace);
}

}  // namespace kcgmm
