#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "model/testing.hpp"

#include <gtest/gtest.h>

using namespace kcgmm;

namespace {
// Brute force in double: α_{n,i} = π_i N(y_n) / Σ_m π_m N(y_n), no tricks.
SufficientStatistics brute_force(const Model& m, const PointSet& pts, const Pose& pose) {
  SufficientStatistics st;
  st.components.resize(m.num_segments());
  st.num_points = pts.size();
  for (std::size_t n = 0; n < pts.size(); ++n) {
    const Vec3 y(pts.x[n], pts.y[n], pts.z[n]);
    std::vector<double> p(m.num_segments());
    double total = 0;
    for (int i = 0; i < m.num_segments(); ++i) {
      const auto& c = pose.components[i];
      const Mat3 Sigma = c.R * m.segments[i].lambda.asDiagonal() * c.R.transpose();
      const Vec3 d = y - c.mu;
      p[i] = c.pi * std::exp(-0.5 * d.dot(Sigma.inverse() * d)) / std::sqrt(std::pow(2 * M_PI, 3) * Sigma.determinant());
      total += p[i];
    }
    st.log_likelihood += std::log(total);
    for (int i = 0; i < m.num_segments(); ++i) {
      const double a = p[i] / total;
      st.components[i].N += a;
      st.components[i].s += a * y;
      st.components[i].S += a * y * y.transpose();
    }
  }
  return st;
}
}  // namespace

TEST(EStep, StatisticsAndLogLikelihoodMatchBruteForce) {
  const Model m = test_models::chain_model();
  JointAngles q = zero_angles(m);
  q.angles[0] = {0.3, -0.2, 0.1};
  q.angles[1] = {0.5, 0.2};
  q.angles[2] = {0.8};
  const Pose truth = forward_kinematics(m, q);
  const PointSet pts = test_models::sample_pose(m, truth, 3000, 7);  // 12000 points: several chunks
  Pose start = truth;
  start.components[1].mu += Vec3(0.004, -0.003, 0.002);  // responsibilities not all 0/1
  const SufficientStatistics fast = e_step(m, pts, start, 2);
  const SufficientStatistics ref = brute_force(m, pts, start);
  EXPECT_NEAR(fast.log_likelihood, ref.log_likelihood, 1e-5 * std::abs(ref.log_likelihood));
  for (int i = 0; i < m.num_segments(); ++i) {
    const auto& a = fast.components[i];
    const auto& b = ref.components[i];
    EXPECT_NEAR(a.N, b.N, 1e-4 * pts.size());
    EXPECT_LT((a.s - b.s).norm(), 1e-5 * pts.size());
    // The scatter about the mean is what the M-steps use: compare it tightly.
    const Vec3 mu = b.s / b.N;
    EXPECT_LT((a.scatter_about(mu) - b.scatter_about(mu)).norm(), 1e-4 * b.scatter_about(mu).norm()) << "segment " << i;
  }
}

TEST(EStep, ResultDoesNotDependOnThreadCount) {
  const Model m = test_models::chain_model();
  const Pose pose = rest_pose(m);
  const PointSet pts = test_models::sample_pose(m, pose, 10000, 8);
  const SufficientStatistics one = e_step(m, pts, pose, 1), two = e_step(m, pts, pose, 2);
  EXPECT_EQ(one.log_likelihood, two.log_likelihood);
  for (int i = 0; i < m.num_segments(); ++i) {
    EXPECT_EQ(one.components[i].N, two.components[i].N);
    EXPECT_EQ(one.components[i].S, two.components[i].S);
  }
}

TEST(EStep, FarPointsStayFinite) {
  const Model m = test_models::chain_model();
  const Pose pose = rest_pose(m);
  PointSet pts;
  pts.push_back(100.f, -50.f, 30.f);  // every density underflows in linear space
  const SufficientStatistics st = e_step(m, pts, pose, 1);
  EXPECT_TRUE(std::isfinite(st.log_likelihood));
  double total = 0;
  for (const auto& c : st.components) total += c.N;
  EXPECT_NEAR(total, 1.0, 1e-6);
}
