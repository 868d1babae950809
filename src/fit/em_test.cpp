#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "fit/m_steps.hpp"
#include "fit/outlier.hpp"
#include "fit/prior.hpp"
#include "model/testing.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/fit.hpp>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include <cstdio>
#include <random>

using namespace kcgmm;

namespace {

Pose truth_pose(const Model& m) {
  JointAngles q = zero_angles(m);
  q.root_rotation = euler::to_matrix(Vec3(0.2, -0.1, 0.4));
  q.angles[0] = {0.4, -0.3, 0.2};
  q.angles[1] = {0.6, 0.3};
  q.angles[2] = {0.9};
  return forward_kinematics(m, q);
}

Pose nudged(const Pose& p, double angle, double shift) {
  Pose s = p;
  for (std::size_t i = 0; i < s.components.size(); ++i) {
    const Vec3 axis = Vec3(std::sin(i + 1.0), std::cos(2.0 * i), 0.5).normalized();
    s.components[i].R = s.components[i].R * so3::axis_angle(axis, angle);
    s.components[i].mu += shift * axis;
  }
  return s;
}

}  // namespace

// F (eq. 8) in double precision, brute force: the property holds in exact
// arithmetic, so check it with an evaluation free of the E-step's float noise.
double objective_in_double(const Model& m, const PointSet& pts, const Pose& pose, double w = 0, double V = 1) {
  double ll = 0;
  for (std::size_t n = 0; n < pts.size(); ++n) {
    const Vec3 y(pts.x[n], pts.y[n], pts.z[n]);
    double total = 0;
    for (int i = 0; i < m.num_segments(); ++i) {
      const auto& c = pose.components[i];
      const Mat3 Sigma = c.R * m.segments[i].lambda.asDiagonal() * c.R.transpose();
      const Vec3 d = y - c.mu;
      total += (1 - w) * c.pi * std::exp(-0.5 * d.dot(Sigma.inverse() * d)) /
               std::sqrt(std::pow(2 * M_PI, 3) * Sigma.determinant());
    }
    ll += std::log(total + w / V);
  }
  return ll + log_prior(m, pose, 1.0);
}

void expect_monotone_em(MStep step, unsigned seed) {
  const Model m = test_models::chain_model();
  const Pose truth = truth_pose(m);
  const PointSet pts = test_models::sample_pose(m, truth, 800, seed);
  Pose pose = nudged(truth, 0.25, 0.008);
  EmOptions opt;
  opt.m_step = step;
  std::vector<double> f{objective_in_double(m, pts, pose)};
  for (int it = 0; it < 30; ++it) {
    const SufficientStatistics st = e_step(m, pts, pose, 1);
    if (step == MStep::paper) {
      paper_m_step(m, st, pose, opt);
    } else {
      gauss_newton_m_step(m, st, pose, opt);
    }
    f.push_back(objective_in_double(m, pts, pose));
  }
  // The float E-step's statistics carry ~1e-7 relative noise, so allow that much.
  for (std::size_t k = 1; k < f.size(); ++k)
    EXPECT_GE(f[k], f[k - 1] - 1e-7 * std::abs(f[k - 1])) << to_string(step) << " iteration " << k;
  EXPECT_GT(f.back(), f.front() + 1.0);
}

TEST(Em, PaperMStepNeverLowersThePenalisedLogLikelihood) { expect_monotone_em(MStep::paper, 12); }

TEST(Em, DefaultMStepNeverLowersThePenalisedLogLikelihood) { expect_monotone_em(MStep::gauss_newton, 13); }

TEST(Em, FitRecordsAnIncreasingObjectiveHistory) {
  const Model m = test_models::chain_model();
  const Pose truth = truth_pose(m);
  const PointSet pts = test_models::sample_pose(m, truth, 800, 16);
  Pose pose = nudged(truth, 0.25, 0.008);
  const EmReport r = fit(m, pts, pose);
  ASSERT_GE(r.objective_history.size(), 3u);
  EXPECT_GT(r.objective_history.back(), r.objective_history.front());
  EXPECT_NEAR(r.objective, r.objective_history.back(), 1e-6 * std::abs(r.objective));
  EXPECT_TRUE(r.converged);
}

TEST(Em, BothMStepsRecoverTheTruePoseFromANearbyStart) {
  const Model m = test_models::chain_model();
  const Pose truth = truth_pose(m);
  const PointSet pts = test_models::sample_pose(m, truth, 1500, 14);
  for (MStep step : {MStep::gauss_newton, MStep::paper}) {
    Pose pose = nudged(truth, 0.2, 0.006);
    EmOptions opt;
    opt.m_step = step;
    opt.max_iterations = 200;
    const EmReport r = fit(m, pts, pose, opt);
    for (int i = 0; i < m.num_segments(); ++i) {
      EXPECT_LT((pose.components[i].mu - truth.components[i].mu).norm(), 2e-3) << to_string(step) << " segment " << i;
      EXPECT_LT(so3::geodesic_angle(pose.components[i].R, truth.components[i].R), 4.0 * M_PI / 180)
          << to_string(step) << " segment " << i;
    }
    for (const auto& res : r.residuals) EXPECT_LT(res.position, 3e-3);
  }
}

// With the constraint weight at 0 and no joints, KC-GMM is an ordinary Gaussian
// mixture whose covariances have fixed eigenvalues Λ_i. That M-step has a closed
// form: μ_i = s_i/N_i, π_i = N_i/N, and R_i puts Λ_i's largest eigenvalue on the
// scatter's largest principal axis (minimising tr(R Λ⁻¹ Rᵀ M)). Run that plain EM
// independently, in double, and compare the fixed points.
TEST(Em, ZeroConstraintWeightReducesToFixedShapeGaussianMixture) {
  Model m = test_models::chain_model();
  m.joints.clear();
  m.compute_tree();  // the stored tree follows the joints
  const Pose truth = truth_pose(test_models::chain_model());
  const PointSet pts = test_models::sample_pose(m, truth, 1000, 15);

  Pose reference = nudged(truth, 0.15, 0.004);
  for (int it = 0; it < 300; ++it) {
    const SufficientStatistics st = e_step(m, pts, reference, 1);
    for (int i = 0; i < m.num_segments(); ++i) {
      auto& c = reference.components[i];
      const auto& s = st.components[i];
      c.pi = s.N / pts.size();
      c.mu = s.s / s.N;
      Eigen::SelfAdjointEigenSolver<Mat3> eig(s.scatter_about(c.mu));
      // Λ's axes sorted by eigenvalue → the scatter's eigenvectors in the same order.
      std::array<int, 3> order{0, 1, 2};
      const Vec3& lambda = m.segments[i].lambda;
      std::sort(order.begin(), order.end(), [&](int a, int b) { return lambda[a] < lambda[b]; });
      Mat3 R;
      for (int k = 0; k < 3; ++k) R.col(order[k]) = eig.eigenvectors().col(k);
      if (R.determinant() < 0) R.col(order[0]) = -R.col(order[0]);
      c.R = R;
    }
  }
  Pose ours = nudged(truth, 0.15, 0.004);
  EmOptions opt;
  opt.constraint_weight = 0;
  opt.max_iterations = 300;
  opt.tolerance = 1e-12;
  opt.gauss_newton_steps = 10;
  fit(m, pts, ours, opt);
  for (int i = 0; i < m.num_segments(); ++i) {
    const auto& a = ours.components[i];
    const auto& b = reference.components[i];
    EXPECT_LT((a.mu - b.mu).norm(), 1e-6) << "segment " << i;
    EXPECT_NEAR(a.pi, b.pi, 1e-6);
    const Mat3 Sa = a.R * m.segments[i].lambda.asDiagonal() * a.R.transpose();
    const Mat3 Sb = b.R * m.segments[i].lambda.asDiagonal() * b.R.transpose();
    EXPECT_LT((Sa - Sb).norm(), 1e-4 * Sb.norm()) << "segment " << i;
  }
}

TEST(Em, EmptyFrameKeepsThePoseAndWarns) {
  const Model m = test_models::chain_model();
  Pose pose = rest_pose(m);
  const Pose before = pose;
  const EmReport r = fit(m, PointSet{}, pose);
  EXPECT_FALSE(r.warnings.empty());
  EXPECT_EQ(pose.components[2].mu, before.components[2].mu);
}

TEST(Em, NonFinitePointIsAnInputError) {
  const Model m = test_models::chain_model();
  Pose pose = rest_pose(m);
  PointSet pts;
  pts.source = "frame7.binvox";
  pts.push_back(0.f, std::nanf(""), 0.f);
  EXPECT_THROW(fit(m, pts, pose), InputError);
}

TEST(Em, InvalidOptionsAreRejected) {
  const Model m = test_models::chain_model();
  Pose pose = rest_pose(m);
  EmOptions opt;
  opt.max_iterations = 0;
  EXPECT_THROW(fit(m, PointSet{}, pose, opt), OptionError);
  EXPECT_THROW(parse_m_step("newton"), OptionError);
}

namespace {

// The chain's points plus `clutter` uniform points in the box 0.25 m around them.
PointSet with_clutter(PointSet pts, int clutter, unsigned seed) {
  float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  for (std::size_t n = 0; n < pts.size(); ++n) {
    const float p[3] = {pts.x[n], pts.y[n], pts.z[n]};
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int c = 0; c < clutter; ++c) {
    float p[3];
    for (int k = 0; k < 3; ++k) p[k] = lo[k] - 0.25f + (hi[k] - lo[k] + 0.5f) * u(rng);
    pts.push_back(p[0], p[1], p[2]);
  }
  return pts;
}

double max_centre_error(const Pose& a, const Pose& b) {
  double e = 0;
  for (std::size_t i = 0; i < a.components.size(); ++i)
    e = std::max(e, (a.components[i].mu - b.components[i].mu).norm());
  return e;
}

}  // namespace

// EM with the outlier component, w fixed or estimated (eq. 12 on w), evaluated
// in double with the outlier's term: never lower.
TEST(Em, OutlierComponentNeverLowersThePenalisedLogLikelihood) {
  const Model m = test_models::chain_model();
  const Pose truth = truth_pose(m);
  const PointSet pts = with_clutter(test_models::sample_pose(m, truth, 800, 21), 600, 22);
  const double V = occupied_box_volume(pts);
  for (bool estimate : {false, true}) {
    Pose pose = nudged(truth, 0.25, 0.008);
    OutlierComponent outlier{0.05, V};
    EmOptions opt;
    std::vector<double> f{objective_in_double(m, pts, pose, outlier.weight, V)};
    for (int it = 0; it < 30; ++it) {
      const SufficientStatistics st = e_step(m, pts, pose, 1, outlier);
      if (estimate) outlier.weight = update_outlier_weight(st.outlier_N, double(pts.size()));
      gauss_newton_m_step(m, st, pose, opt);
      f.push_back(objective_in_double(m, pts, pose, outlier.weight, V));
    }
    for (std::size_t k = 1; k < f.size(); ++k)
      EXPECT_GE(f[k], f[k - 1] - 1e-7 * std::abs(f[k - 1])) << (estimate ? "estimated" : "fixed") << " iteration " << k;
    EXPECT_GT(f.back(), f.front() + 1.0);
    if (estimate) {
      EXPECT_NEAR(outlier.weight, 600.0 / pts.size(), 0.05);  // w finds the clutter's share
    }
  }
}

// Uniform clutter drags a plain mixture's segments; the outlier component keeps
// them on the body.
TEST(Em, OutlierComponentKeepsTheFitOnTheBodyUnderClutter) {
  const Model m = test_models::chain_model();
  const Pose truth = truth_pose(m);
  const PointSet pts = with_clutter(test_models::sample_pose(m, truth, 800, 23), 800, 24);
  auto run = [&](double w, bool estimate) {
    Pose pose = nudged(truth, 0.1, 0.004);
    EmOptions opt;
    opt.outlier_weight = w;
    opt.estimate_outlier_weight = estimate;
    const EmReport r = fit(m, pts, pose, opt);
    if (w > 0) {
      EXPECT_GT(r.outlier_share, 0.1);
      EXPECT_GT(r.outlier_volume, 0.0);
    }
    return max_centre_error(pose, truth);
  };
  const double off = run(0, false), fixed = run(0.2, false), estimated = run(0.05, true);
  std::printf("max centre error under clutter: off %.4f m, fixed w 0.2 %.4f m, estimated %.4f m\n", off, fixed,
              estimated);
  // Measured: off 6.8 cm, with the outlier 0.28 cm (fixed and estimated).
  EXPECT_GT(off, 0.03);
  EXPECT_LT(fixed, 0.01);
  EXPECT_LT(estimated, 0.01);
}

TEST(Em, OutlierOptionsAreValidatedAndPaperStaysThePapers) {
  EmOptions opt;
  opt.outlier_weight = 1.0;
  EXPECT_FALSE(opt.validate().empty());
  opt.outlier_weight = -0.1;
  EXPECT_FALSE(opt.validate().empty());
  opt.outlier_weight = 0;
  opt.estimate_outlier_weight = true;
  EXPECT_FALSE(opt.validate().empty());  // nothing to estimate from
  opt.outlier_weight = 0.05;
  EXPECT_TRUE(opt.validate().empty());
  opt.m_step = MStep::paper;
  EXPECT_EQ(opt.effective_outlier_weight(), 0.0);
  opt.outlier_with_paper_m_step = true;
  EXPECT_EQ(opt.effective_outlier_weight(), 0.05);
}

// SQUAREM (EmOptions::acceleration): the same optimum as plain EM, an objective
// that never falls along the way, fewer E-steps on a fit that plain EM crawls.
TEST(Em, SquaremReachesPlainEmsOptimumWithFewerESteps) {
  const Model m = test_models::chain_model();
  const Pose truth = truth_pose(m);
  const PointSet pts = test_models::sample_pose(m, truth, 800, 21);
  EmOptions plain;
  plain.max_iterations = 1000;
  plain.tolerance = 1e-10;
  EmOptions accelerated = plain;
  accelerated.acceleration = Acceleration::squarem;
  Pose a = nudged(truth, 0.5, 0.03), b = a;
  const EmReport ra = fit(m, pts, a, plain);
  const EmReport rb = fit(m, pts, b, accelerated);
  ASSERT_TRUE(ra.converged);
  ASSERT_TRUE(rb.converged);
  EXPECT_EQ(ra.e_steps, ra.iterations + 1);
  EXPECT_GT(rb.accelerations, 0);
  EXPECT_LT(rb.e_steps, ra.e_steps);
  // Jumps are kept only when F rises; plain steps may lose the float E-step's ~1e-7 noise.
  for (std::size_t k = 1; k < rb.objective_history.size(); ++k)
    EXPECT_GE(rb.objective_history[k], rb.objective_history[k - 1] - 1e-7 * std::abs(rb.objective_history[k - 1]))
        << "step " << k;
  EXPECT_NEAR(rb.objective, ra.objective, 1e-6 * std::abs(ra.objective));
  for (int i = 0; i < m.num_segments(); ++i) {
    EXPECT_LT((a.components[i].mu - b.components[i].mu).norm(), 1e-3) << "segment " << i;
    EXPECT_LT(so3::geodesic_angle(a.components[i].R, b.components[i].R), 0.5 * M_PI / 180) << "segment " << i;
  }
  std::printf("plain: %d E-steps, F %.6f; squarem: %d E-steps (%d jumps kept), F %.6f\n", ra.e_steps, ra.objective,
              rb.e_steps, rb.accelerations, rb.objective);
  EmOptions paper = accelerated;  // the paper's M-step stays plain EM
  paper.m_step = MStep::paper;
  Pose c = nudged(truth, 0.2, 0.006);
  EXPECT_EQ(fit(m, pts, c, paper).accelerations, 0);
}

TEST(Em, ParameterToleranceStopsWhenTheSegmentsStopMoving) {
  const Model m = test_models::chain_model();
  const Pose truth = truth_pose(m);
  const PointSet pts = test_models::sample_pose(m, truth, 800, 22);
  EmOptions strict;
  strict.tolerance = 1e-15;  // the objective test (almost) never fires
  strict.max_iterations = 300;
  EmOptions moved = strict;
  moved.parameter_tolerance = 1e-4;  // m (the points are not a grid)
  Pose a = nudged(truth, 0.25, 0.008), b = a;
  const EmReport ra = fit(m, pts, a, strict);
  const EmReport rb = fit(m, pts, b, moved);
  EXPECT_TRUE(rb.converged);
  EXPECT_LT(rb.iterations, ra.iterations);
  for (int i = 0; i < m.num_segments(); ++i) EXPECT_LT((a.components[i].mu - b.components[i].mu).norm(), 2e-3);
  EmOptions bad;
  bad.parameter_tolerance = -1;
  EXPECT_FALSE(bad.validate().empty());
}
