// The default M-step: Levenberg–Marquardt over every (μ_i, R_i) at once.
//
// For fixed responsibilities the M-step objective is an exact sum of squares
// E = ½ Σ ‖r‖² = −Q + const (prior.hpp), built from the statistics alone:
//   data, per component i (C_i = Σ_k l_k l_kᵀ the centred scatter, ȳ_i = s_i/N_i):
//     r_k = Λ^{-½} R_iᵀ l_k  (k = 1..3),   r_0 = √N_i Λ^{-½} R_iᵀ (ȳ_i − μ_i);
//   constraints, whitened: √(w)/σ_s c_s, √(w)/σ_a c_h, √(w)/σ_a c_r;
//   joint limits (joint_limits.hpp), when on: e_k/σ_lim for each angle out of range;
//   temporal prior, when on: (μ_i − μ_i^anchor)/σ_t.
// Rotations move on SO(3), R ← R exp(ω̂), so there is no gimbal lock; the
// normal equations are assembled block by block (each residual touches one or
// two components) and solved by block elimination along the tree
// (tree_solver.hpp). Structures and scratch live in the EM workspace.
#include "fit/constraints.hpp"
#include "fit/m_steps.hpp"
#include "fit/prior.hpp"

#include <Eigen/Eigenvalues>

namespace kcgmm {

namespace {

DataFactor data_factor(const ComponentStatistics& st) {
  DataFactor f;
  f.L.setZero();
  if (st.N <= 1e-12) return f;
  f.mean = st.s / st.N;
  const Mat3 C = st.S - st.s * st.s.transpose() / st.N;
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  eig.computeDirect(0.5 * (C + C.transpose()));
  for (int k = 0; k < 3; ++k) f.L.col(k) = std::sqrt(std::max(eig.eigenvalues()[k], 0.0)) * eig.eigenvectors().col(k);
  f.sqrt_N = std::sqrt(st.N);
  return f;
}

// Normal equations H δ = −g of E at `pose`.
void linearise(const Model& model, const std::vector<DataFactor>& factors, const Pose& pose, double w,
               double limit_sigma, const Pose* anchor, double temporal_sigma, NormalEquations& H) {
  const int K = model.num_segments();
  H.reset(K);
  Eigen::VectorXd& g = H.g;
  for (int i = 0; i < K; ++i) {
    const auto& c = pose.components[i];
    const DataFactor& f = factors[i];
    const Vec3 iw = model.segments[i].lambda.cwiseInverse().cwiseSqrt();  // Λ^{-½}
    const Mat3 Rt = c.R.transpose();
    Mat6 Hi = Mat6::Zero();
    Vec6 gi = Vec6::Zero();
    for (int k = 0; k < 3; ++k) {  // r_k: rotation only; ∂/∂ω (Rᵀ l) = hat(Rᵀ l)
      const Vec3 u = Rt * f.L.col(k);
      const Vec3 r = iw.cwiseProduct(u);
      const Mat3 Jw = iw.asDiagonal() * so3::hat(u);
      Hi.block<3, 3>(3, 3) += Jw.transpose() * Jw;
      gi.segment<3>(3) += Jw.transpose() * r;
    }
    if (f.sqrt_N > 0) {  // r_0
      const Vec3 u = Rt * (f.mean - c.mu);
      const Vec3 r = f.sqrt_N * iw.cwiseProduct(u);
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = -f.sqrt_N * iw.asDiagonal() * Rt;
      J.rightCols<3>() = f.sqrt_N * iw.asDiagonal() * so3::hat(u);
      Hi += J.transpose() * J;
      gi += J.transpose() * r;
    }
    H.add_diagonal(i, Hi);
    g.segment<6>(6 * i) += gi;
  }
  if (anchor && temporal_sigma > 0) {  // r = (μ_i − μ_i^anchor)/σ_t, ∂r/∂μ_i = I/σ_t
    const double s = 1.0 / temporal_sigma;
    for (int i = 0; i < K; ++i) {
      Mat6 t = Mat6::Zero();
      t.diagonal().head<3>().setConstant(s * s);
      H.add_diagonal(i, t);
      g.segment<3>(6 * i) += s * s * (pose.components[i].mu - anchor->components[i].mu);
    }
  }
  // Each constraint (whitened) touches its head and tail. The limits go in
  // before the joint constraints: the sums' order is part of the result.
  auto add = [&](int, const auto& c) {
    const auto r = c.whitened();
    H.add_pair<std::decay_t<decltype(c)>::dim>(c.head(), c.tail(), r.r, r.J_head, r.J_tail);
  };
  for_each_constraint(model, pose, {.limit_sigma = limit_sigma}, add);
  for_each_constraint(model, pose, {.weight = w}, add);
}

// p = pose moved by δ (p's storage reused).
void retract(const Pose& pose, const Eigen::VectorXd& delta, Pose& p) {
  p = pose;
  for (std::size_t i = 0; i < p.components.size(); ++i) {
    p.components[i].mu += delta.segment<3>(6 * i);
    p.components[i].R = p.components[i].R * so3::exp(delta.segment<3>(6 * i + 3));
  }
}

}  // namespace

double temporal_log_prior(const Pose& pose, const Pose* anchor, double sigma) {
  if (!anchor || !(sigma > 0)) return 0.0;
  double total = 0;
  for (std::size_t i = 0; i < pose.components.size(); ++i)
    total += (pose.components[i].mu - anchor->components[i].mu).squaredNorm();
  return -0.5 * total / (sigma * sigma);
}

int gauss_newton_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options,
                        const Pose* anchor, EmWorkspace& workspace) {
  workspace.check(model);
  GaussNewtonWorkspace& ws = workspace.gauss_newton;
  if (!ws.solver) ws.solver.emplace(model);
  const double w = options.constraint_weight;
  if (options.update_weights) update_weights(stats, pose);
  const int K = model.num_segments();
  std::vector<DataFactor>& factors = ws.factors;
  factors.resize(K);
  for (int i = 0; i < K; ++i) factors[i] = data_factor(stats.components[i]);

  const double limit_sigma = options.effective_joint_limit_sigma();
  auto objective = [&](const Pose& p) {
    return m_step_objective(model, stats, p, w) + joint_limit_log_prior(model, p, limit_sigma) +
           temporal_log_prior(p, anchor, options.temporal_sigma);
  };
  double q = objective(pose);
  double lambda = 1e-6;
  int accepted = 0;
  NormalEquations& H = ws.H;
  Pose& trial = ws.trial;
  for (int step = 0; step < options.gauss_newton_steps; ++step) {
    linearise(model, factors, pose, w, limit_sigma, anchor, options.temporal_sigma, H);
    H.diagonal_vector(ws.h);
    ws.diag = ws.h.cwiseMax(1e-9 * std::max(1.0, ws.h.maxCoeff()));
    bool improved = false;
    for (int tries = 0; tries < 12; ++tries) {
      ws.shift = lambda * ws.diag;
      if (!ws.solver->solve(H, ws.shift, ws.delta) || !ws.delta.allFinite()) {
        lambda *= 10;
        continue;
      }
      retract(pose, ws.delta, trial);
      const double q_trial = objective(trial);
      if (q_trial >= q) {
        const bool tiny = q_trial - q <= 1e-12 * std::abs(q);
        std::swap(pose, trial);
        q = q_trial;
        lambda = std::max(lambda / 4, 1e-9);
        improved = !tiny;
        ++accepted;
        break;
      }
      lambda *= 8;
    }
    if (!improved) break;
  }
  for (auto& c : pose.components) c.R = so3::project(c.R);  // remove round-off drift
  return accepted;
}

int gauss_newton_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options,
                        const Pose* anchor) {
  EmWorkspace workspace(model);
  return gauss_newton_m_step(model, stats, pose, options, anchor, workspace);
}

}  // namespace kcgmm
