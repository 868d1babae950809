#include "fit/m_steps.hpp"
#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "fit/prior.hpp"
#include "model/testing.hpp"

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include <limits>
#include <string>

using namespace kcgmm;

namespace {

Pose perturbed_pose(const Model& m, unsigned seed, double angle = 0.3, double shift = 0.01) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Pose p = rest_pose(m);
  for (auto& c : p.components) {
    c.R = euler::to_matrix(angle * Vec3(u(rng), u(rng), u(rng)));
    c.mu += shift * Vec3(u(rng), u(rng), u(rng));
  }
  return p;
}

template <class F>
auto mean_fd(const Pose& p, int comp, int k, F f) {
  const double h = 1e-6;
  Pose a = p, b = p;
  a.components[comp].mu[k] += h;
  b.components[comp].mu[k] -= h;
  const decltype(f(p)) d = (f(a) - f(b)) / (2 * h);
  return d;
}

}  // namespace

// The Jacobians of each constraint type: model/joint_constraint_test.cpp.

TEST(PaperMStep, EulerGradientOfObjectiveMatchesFiniteDifferences) {
  // Covers eq. 19–20 (data) and eq. 21–26 (every constraint type) at once.
  const Model m = test_models::chain_model(2e-3, 0.05);
  const Pose truth = perturbed_pose(m, 4, 0.2, 0.0);
  const PointSet pts = test_models::sample_pose(m, truth, 500, 9);
  const Pose p = perturbed_pose(m, 5);
  const SufficientStatistics st = e_step(m, pts, p, 1);
  const Eigen::VectorXd g = orientation_gradient(m, st, p, 1.0);
  for (int i = 0; i < m.num_segments(); ++i) {
    const Vec3 theta = euler::from_matrix(p.components[i].R);
    for (int k = 0; k < 3; ++k) {
      const double h = 1e-6;
      Pose a = p, b = p;
      Vec3 ta = theta, tb = theta;
      ta[k] += h;
      tb[k] -= h;
      a.components[i].R = euler::to_matrix(ta);
      b.components[i].R = euler::to_matrix(tb);
      const double fd = (m_step_objective(m, st, a, 1.0) - m_step_objective(m, st, b, 1.0)) / (2 * h);
      EXPECT_NEAR(g[3 * i + k], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "segment " << i << " angle " << k;
    }
  }
}

TEST(PaperMStep, MeanSolveMatchesDenseReferenceAndZeroesTheGradient) {
  const Model m = test_models::chain_model();
  const Pose truth = perturbed_pose(m, 6, 0.2, 0.0);
  const PointSet pts = test_models::sample_pose(m, truth, 400, 10);
  const Pose p = perturbed_pose(m, 7);
  const SufficientStatistics st = e_step(m, pts, p, 1);
  Eigen::SparseMatrix<double> A;
  Eigen::VectorXd b;
  assemble_mean_system(m, st, p, 1.0, A, b);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(A);
  EXPECT_LT((dense - dense.transpose()).norm(), 1e-9 * dense.norm());
  const Eigen::VectorXd reference = dense.ldlt().solve(b);
  Pose solved = p;
  solve_means(m, st, solved, 1.0);
  for (int i = 0; i < m.num_segments(); ++i)
    EXPECT_LT((solved.components[i].mu - reference.segment<3>(3 * i)).norm(), 1e-10);
  // Independent check: ∂Q/∂μ = 0 at the solution (finite differences of Q).
  auto Q = [&](const Pose& q) { return m_step_objective(m, st, q, 1.0); };
  for (int i = 0; i < m.num_segments(); ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(mean_fd(solved, i, k, Q), 0.0, 1e-3) << "segment " << i;
}

TEST(PaperMStep, AFailedMeanSolveKeepsTheMeansAndWarnsOncePerRun) {
  const Model m = test_models::chain_model();
  const Pose p = perturbed_pose(m, 12);
  const PointSet pts = test_models::sample_pose(m, p, 200, 13);
  SufficientStatistics st = e_step(m, pts, p, 1);
  st.components[1].N = std::numeric_limits<double>::quiet_NaN();  // poisoned statistics
  st.components[1].s.setConstant(std::numeric_limits<double>::quiet_NaN());
  Pose a = p, b = p;
  testing::internal::CaptureStderr();
  solve_means(m, st, a, 1.0);
  solve_means(m, st, b, 1.0);
  const std::string err = testing::internal::GetCapturedStderr();
  for (int i = 0; i < m.num_segments(); ++i) {
    EXPECT_EQ(a.components[i].mu, p.components[i].mu);
    EXPECT_EQ(b.components[i].mu, p.components[i].mu);
  }
  const std::size_t first = err.find("eq. 16");
  ASSERT_NE(first, std::string::npos) << err;
  EXPECT_EQ(err.find("eq. 16", first + 1), std::string::npos) << "warned twice: " << err;
}

TEST(GaussNewtonMStep, NeverLowersTheMStepObjectiveAndBeatsThePaperStep) {
  const Model m = test_models::chain_model();
  const Pose truth = perturbed_pose(m, 8, 0.3, 0.0);
  const PointSet pts = test_models::sample_pose(m, truth, 400, 11);
  const Pose start = perturbed_pose(m, 9, 0.3, 0.005);
  const SufficientStatistics st = e_step(m, pts, start, 1);
  EmOptions opt;
  opt.update_weights = false;
  Pose gn = start, paper = start;
  opt.gauss_newton_steps = 20;
  gauss_newton_m_step(m, st, gn, opt);
  paper_m_step(m, st, paper, opt);
  const double q0 = m_step_objective(m, st, start, 1.0);
  EXPECT_GT(m_step_objective(m, st, gn, 1.0), q0);
  EXPECT_GT(m_step_objective(m, st, paper, 1.0), q0);
  EXPECT_GE(m_step_objective(m, st, gn, 1.0), m_step_objective(m, st, paper, 1.0));
}
