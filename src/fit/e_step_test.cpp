#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "fit/point_order.hpp"
#include "model/testing.hpp"

#include <kcgmm/core/model_file.hpp>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdio>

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
void expect_matches_brute_force(const Model& m, const PointSet& pts, const Pose& pose,
                                const SufficientStatistics& fast) {
  const SufficientStatistics ref = brute_force(m, pts, pose);
  EXPECT_NEAR(fast.log_likelihood, ref.log_likelihood, 1e-5 * std::abs(ref.log_likelihood));
  for (int i = 0; i < m.num_segments(); ++i) {
    const auto& a = fast.components[i];
    const auto& b = ref.components[i];
    EXPECT_NEAR(a.N, b.N, 1e-4 * pts.size()) << m.segments[i].name;
    EXPECT_LT((a.s - b.s).norm(), 1e-5 * pts.size()) << m.segments[i].name;
    // The scatter about the mean is what the M-steps use: compare it tightly.
    const Vec3 mu = b.s / b.N;
    EXPECT_LT((a.scatter_about(mu) - b.scatter_about(mu)).norm(), 1e-4 * b.scatter_about(mu).norm())
        << m.segments[i].name;
  }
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
  expect_matches_brute_force(m, pts, start, e_step(m, pts, start, 2));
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

// The E-step leaves a component out of a block of points when its density is
// below e^−16 of another's everywhere in the block's box (e_step.cpp). On a
// whole body with points in Z-order, most blocks skip components; the
// statistics still match the brute force.
TEST(EStep, ComponentsFarFromABlockAreLeftOutWithoutChangingTheStatistics) {
  const Model m = resolve_model("body");
  const Pose pose = rest_pose(m);
  PointSet pts = test_models::sample_pose(m, pose, 800, 11);
  order_by_locality(pts);
  Pose start = pose;
  start.components[3].mu += Vec3(0.01, -0.004, 0.006);
  expect_matches_brute_force(m, pts, start, e_step(m, pts, start, 1));
  // A segment moved 3 m away from every point is left out of every block: its
  // statistics are exactly 0, where the brute force has ~e^−1000.
  Pose away = start;
  away.components[5].mu += Vec3(3, 0, 0);
  const SufficientStatistics far = e_step(m, pts, away, 1);
  EXPECT_EQ(far.components[5].N, 0.0);
  EXPECT_EQ(far.components[5].S, Mat3::Zero());
  EXPECT_NEAR(brute_force(m, pts, away).components[5].N, 0.0, 1e-12);
}

// The body at rest on a 2 cm lattice, listed as a voxel file lists it: by
// columns (x slabs, then y, z fastest).
PointSet body_voxels(const Model& m, const Pose& pose) {
  Eigen::AlignedBox3d box;
  for (const auto& c : pose.components) box.extend(c.mu);
  box.min().array() -= 0.4;
  box.max().array() += 0.4;
  PointSet pts;
  pts.voxel_size = 0.02;
  for (double x = box.min().x(); x < box.max().x(); x += 0.02)
    for (double y = box.min().y(); y < box.max().y(); y += 0.02)
      for (double z = box.min().z(); z < box.max().z(); z += 0.02)
        for (int i = 0; i < m.num_segments(); ++i) {
          const auto& c = pose.components[i];
          if (m.segments[i].shape.contains(c.R.transpose() * (Vec3(x, y, z) - c.mu))) {
            pts.push_back(float(x), float(y), float(z));
            break;
          }
        }
  return pts;
}

TEST(PointOrder, ZOrderKeepsEveryPointAndPutsNeighboursTogether) {
  const Model m = resolve_model("body");
  PointSet pts = body_voxels(m, rest_pose(m));
  ASSERT_GT(pts.size(), 5000u);
  const PointSet before = pts;
  order_by_locality(pts);
  ASSERT_EQ(pts.size(), before.size());
  const auto sorted = [](const PointSet& p) {
    std::vector<std::array<float, 3>> v;
    for (std::size_t i = 0; i < p.size(); ++i) v.push_back({p.x[i], p.y[i], p.z[i]});
    std::sort(v.begin(), v.end());
    return v;
  };
  EXPECT_EQ(sorted(pts), sorted(before));  // the same points
  // Blocks of 256 consecutive points span far less in Z-order than in column
  // order, where a block holds whole columns through the torso or a leg.
  const auto mean_block_diagonal = [](const PointSet& p) {
    double total = 0;
    int blocks = 0;
    for (std::size_t b = 0; b + 256 <= p.size(); b += 256, ++blocks) {
      Eigen::AlignedBox3f box;
      for (std::size_t i = b; i < b + 256; ++i) box.extend(Eigen::Vector3f(p.x[i], p.y[i], p.z[i]));
      total += box.diagonal().norm();
    }
    return total / blocks;
  };
  const double z_order = mean_block_diagonal(pts), columns = mean_block_diagonal(before);
  std::printf("mean diagonal of a 256-point block: columns %.3f m, Z-order %.3f m\n", columns, z_order);
  EXPECT_LT(z_order, 0.35 * columns);  // measured 0.380 against 1.258 m
}
