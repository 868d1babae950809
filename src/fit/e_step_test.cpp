#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "model/testing.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace kcgmm;

namespace {
// Brute force in double: α_{n,i} = π_i N(y_n) / Σ_m π_m N(y_n), no tricks; with
// an outlier weight w > 0 over volume V, p(y) = w/V + (1 − w) Σ_i π_i N(y).
SufficientStatistics brute_force(const Model& m, const PointSet& pts, const Pose& pose, double w = 0, double V = 1) {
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
      p[i] = (1 - w) * c.pi * std::exp(-0.5 * d.dot(Sigma.inverse() * d)) /
             std::sqrt(std::pow(2 * M_PI, 3) * Sigma.determinant());
      total += p[i];
    }
    total += w / V;
    st.outlier_N += (w / V) / total;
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

TEST(EStep, OutlierComponentMatchesBruteForce) {
  const Model m = test_models::chain_model();
  JointAngles q = zero_angles(m);
  q.angles[1] = {0.5, 0.2};
  const Pose truth = forward_kinematics(m, q);
  PointSet pts = test_models::sample_pose(m, truth, 3000, 9);
  // Clutter a segment cannot explain, so the outlier takes a visible share.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  for (int k = 0; k < 1500; ++k) pts.push_back(u(rng), u(rng), u(rng));
  Pose start = truth;
  start.components[2].mu += Vec3(0.005, 0.002, -0.003);
  const OutlierComponent outlier{0.1, occupied_box_volume(pts)};
  ASSERT_GT(outlier.volume, 0.2);  // the clutter's 0.6 m box
  const SufficientStatistics fast = e_step(m, pts, start, 2, outlier);
  const SufficientStatistics ref = brute_force(m, pts, start, outlier.weight, outlier.volume);
  EXPECT_NEAR(fast.log_likelihood, ref.log_likelihood, 1e-5 * std::abs(ref.log_likelihood));
  EXPECT_NEAR(fast.outlier_N, ref.outlier_N, 1e-4 * pts.size());
  EXPECT_GT(ref.outlier_N, 1000.0);  // most of the clutter
  double total = fast.outlier_N;
  for (int i = 0; i < m.num_segments(); ++i) {
    const auto& a = fast.components[i];
    const auto& b = ref.components[i];
    total += a.N;
    EXPECT_NEAR(a.N, b.N, 1e-4 * pts.size()) << "segment " << i;
    EXPECT_LT((a.s - b.s).norm(), 1e-5 * pts.size()) << "segment " << i;
    const Vec3 mu = b.s / b.N;
    EXPECT_LT((a.scatter_about(mu) - b.scatter_about(mu)).norm(), 1e-4 * b.scatter_about(mu).norm()) << "segment " << i;
  }
  EXPECT_NEAR(total, double(pts.size()), 1e-3 * pts.size());  // responsibilities still sum to 1 per point
  // Off, the statistics are exactly the plain mixture's.
  const SufficientStatistics off = e_step(m, pts, start, 2, OutlierComponent{});
  const SufficientStatistics plain = e_step(m, pts, start, 2);
  EXPECT_EQ(off.log_likelihood, plain.log_likelihood);
  EXPECT_EQ(off.outlier_N, 0.0);
}

TEST(EStep, OccupiedBoxVolumeCoversTheVoxels) {
  PointSet pts;
  pts.voxel_size = 0.02;
  pts.push_back(0.f, 0.f, 0.f);
  pts.push_back(1.f, 0.5f, 0.f);  // flat in z: one voxel thick
  EXPECT_NEAR(occupied_box_volume(pts), 1.02 * 0.52 * 0.02, 1e-6);
  EXPECT_NEAR(update_outlier_weight(5, 100), 0.05, 1e-12);
  EXPECT_EQ(update_outlier_weight(0, 100), kMinOutlierWeight);
  EXPECT_EQ(update_outlier_weight(90, 100), kMaxOutlierWeight);
}
