// The two M-steps. Both read only sufficient statistics and never lower the
// M-step objective Q (prior.hpp), so EM with either never lowers F (eq. 8).
#pragma once

#include "fit/em_workspace.hpp"
#include "fit/statistics.hpp"

#include <kcgmm/core/fit.hpp>

#include <Eigen/Sparse>

namespace kcgmm {

// π_i = N_i / N (eq. 12), floored so that ln π stays finite, renormalised.
void update_weights(const SufficientStatistics& stats, Pose& pose);

// Eq. 16 (NOTES.md's reading): for fixed rotations, the means maximising Q solve
//   (N_i Σ_i⁻¹ + Σ_m S_im) μ_i − Σ_m S_im μ_m = Σ_i⁻¹ s_i + Σ_m S_im (p_m − p_i),
// S_im = w/σ_s² I₃, p_i = R_i a_im. One sparse SPD 3K×3K system with the
// sparsity of the kinematic tree, solved by sparse LDLᵀ. When that fails (or
// gives a non-finite solution) the means are kept and a warning goes to stderr,
// once per process. With a workspace, A's pattern and its symbolic
// factorisation are built once (em_workspace.hpp); without, afresh.
void assemble_mean_system(const Model& model, const SufficientStatistics& stats, const Pose& pose, double w,
                          Eigen::SparseMatrix<double>& A, Eigen::VectorXd& b);
void solve_means(const Model& model, const SufficientStatistics& stats, Pose& pose, double w, MeanSystem& system);
void solve_means(const Model& model, const SufficientStatistics& stats, Pose& pose, double w);

// ∇_θ Q for every component's Euler angles (eq. 19–26), means fixed; 3K vector.
Eigen::VectorXd orientation_gradient(const Model& model, const SufficientStatistics& stats, const Pose& pose, double w);

// The paper's M-step: eq. 12, eq. 16, then `steps` gradient-ascent steps on θ
// (eq. 17) with a backtracking (Armijo) step length.
void paper_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options,
                  EmWorkspace& workspace);
void paper_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options);

// The default M-step: eq. 12, then Levenberg–Marquardt on all (μ_i, R_i) jointly,
// rotations on SO(3). Returns the number of accepted steps. With
// options.temporal_sigma > 0, `anchor` (the fit's start) holds the temporal
// prior's centres (required then). Throws OptionError when the joints are not a
// forest (tree_solver.hpp).
int gauss_newton_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options,
                        const Pose* anchor, EmWorkspace& workspace);
int gauss_newton_m_step(const Model& model, const SufficientStatistics& stats, Pose& pose, const EmOptions& options,
                        const Pose* anchor = nullptr);
// The temporal prior −½ Σ_i ‖μ_i − μ_i^anchor‖² / σ_t² (0 when sigma <= 0 or no anchor).
double temporal_log_prior(const Pose& pose, const Pose* anchor, double sigma);

}  // namespace kcgmm
