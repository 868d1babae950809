#include "model/testing.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/quality.hpp>
#include <kcgmm/synth/hand.hpp>

#include <gtest/gtest.h>

using namespace kcgmm;

namespace {

Pose chain_pose(const Model& m) {
  JointAngles q = zero_angles(m);
  q.root_rotation = euler::to_matrix(Vec3(0.2, -0.1, 0.4));
  q.angles[1] = {0.6, 0.3};
  q.angles[2] = {0.9};
  return forward_kinematics(m, q);
}

// The quality's counts in double, point by point: smallest Mahalanobis distance
// and most likely component (no outlier).
void brute_force(const Model& m, const PointSet& pts, const Pose& pose, double& explained,
                 std::vector<double>& support) {
  support.assign(m.num_segments(), 0.0);
  explained = 0;
  for (std::size_t n = 0; n < pts.size(); ++n) {
    const Vec3 y(pts.x[n], pts.y[n], pts.z[n]);
    double best = -1e300, min_d2 = 1e300;
    int arg = -1;
    for (int i = 0; i < m.num_segments(); ++i) {
      const auto& c = pose.components[i];
      const Mat3 Sigma = c.R * m.segments[i].lambda.asDiagonal() * c.R.transpose();
      const double d2 = (y - c.mu).dot(Sigma.inverse() * (y - c.mu));
      const double lp = std::log(c.pi) - 0.5 * d2 - 0.5 * std::log(Sigma.determinant());
      min_d2 = std::min(min_d2, d2);
      if (lp > best) best = lp, arg = i;
    }
    explained += min_d2 <= 9.0;
    support[arg] += 1;
  }
  explained /= double(pts.size());
}

EmReport report_for(const PointSet& pts) {
  EmReport r;
  r.log_likelihood = 2.5 * double(pts.size());
  return r;
}

}  // namespace

TEST(Quality, CorrectFitExplainsTheHullAndMatchesBruteForce) {
  const Model m = test_models::chain_model();
  const Pose pose = chain_pose(m);
  const PointSet pts = voxelize(m, pose, 0.004).to_points();
  ASSERT_GT(pts.size(), 1000u);
  const FitQuality q = fit_quality(m, pts, pose, report_for(pts));
  double explained = 0;
  std::vector<double> support;
  brute_force(m, pts, pose, explained, support);
  EXPECT_NEAR(q.explained, explained, 1e-3);
  EXPECT_GT(q.explained, 0.99);
  EXPECT_NEAR(q.log_likelihood_per_point, 2.5, 1e-12);
  EXPECT_FALSE(q.has_outlier);
  ASSERT_EQ(q.support.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(q.support[i].points, support[i], 2 + 1e-3 * pts.size()) << "segment " << i;
    // A voxelised solid holds about volume / voxel³ voxels.
    EXPECT_NEAR(q.support[i].points / q.support[i].expected, 1.0, 0.25) << "segment " << i;
  }
  EXPECT_FALSE(q.lost) << q.lost_reason;
}

TEST(Quality, SegmentLeftBehindIsLostByExplainedShare) {
  const Model m = test_models::chain_model();
  const Pose truth = chain_pose(m);
  const PointSet pts = voxelize(m, truth, 0.004).to_points();
  Pose off = truth;
  for (int i = 1; i < 4; ++i) off.components[i].mu += Vec3(0.0, 0.0, 0.3);  // a limb far from its voxels
  // The chain's base holds most of its volume, so three limbs off leave ~0.8
  // explained: lost under a 0.9 threshold (the default 0.75 catches collapses).
  LostRule rule;
  rule.min_explained = 0.9;
  const FitQuality q = fit_quality(m, pts, off, report_for(pts), rule);
  EXPECT_LT(q.explained, 0.9);
  EXPECT_GT(q.explained, 0.5);
  EXPECT_TRUE(q.lost);
  EXPECT_NE(q.lost_reason.find("explained"), std::string::npos) << q.lost_reason;
}

TEST(Quality, SegmentWithoutSupportIsLostAndNamed) {
  const Model m = test_models::chain_model();
  const Pose truth = chain_pose(m);
  // The voxels of the first three segments only: everything is explained, but
  // the last segment has nothing.
  Model first_three = m;
  first_three.segments.pop_back();
  first_three.joints.pop_back();
  first_three.sites.clear();
  Pose three = truth;
  three.components.pop_back();
  const PointSet pts = voxelize(first_three, three, 0.004).to_points();
  LostRule rule;
  rule.min_support = 0.2;
  const FitQuality q = fit_quality(m, pts, truth, report_for(pts), rule);
  EXPECT_GT(q.explained, 0.99);
  EXPECT_LT(q.support[3].points, 0.2 * q.support[3].expected);
  EXPECT_TRUE(q.lost);
  EXPECT_NE(q.lost_reason.find("'" + m.segments[3].name + "'"), std::string::npos) << q.lost_reason;
  // The default rule does not judge support (min_support 0): kept.
  EXPECT_FALSE(fit_quality(m, pts, truth, report_for(pts)).lost);
}

TEST(Quality, OutlierPointsCountForNoSegment) {
  const Model m = test_models::chain_model();
  const Pose pose = chain_pose(m);
  PointSet pts = voxelize(m, pose, 0.004).to_points();
  const std::size_t body = pts.size();
  for (int k = 0; k < 200; ++k) pts.push_back(1.0f + 0.001f * k, -1.0f, 0.5f);  // far clutter
  EmReport r = report_for(pts);
  r.outlier_weight = 0.05;
  r.outlier_volume = 2.0;
  r.outlier_share = 0.04;
  const FitQuality q = fit_quality(m, pts, pose, r);
  EXPECT_TRUE(q.has_outlier);
  EXPECT_EQ(q.outlier_share, 0.04);
  double assigned = 0;
  for (const auto& s : q.support) assigned += s.points;
  EXPECT_NEAR(assigned, double(body), 0.002 * body);
  EXPECT_NEAR(q.explained, double(body) / pts.size(), 0.01);
}

TEST(Quality, EmptyFrameIsLostAndBadRuleRejected) {
  const Model m = test_models::chain_model();
  const FitQuality q = fit_quality(m, PointSet{}, rest_pose(m), EmReport{});
  EXPECT_TRUE(q.lost);
  EXPECT_EQ(q.lost_reason, "empty frame");
  LostRule bad;
  bad.min_explained = 1.5;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(fit_quality(m, PointSet{}, rest_pose(m), EmReport{}, bad), OptionError);
}

// The limit criterion: a joint beyond its range of motion, measured as the
// displacement at its tail segment's far end (angle × length; a twist × width).
TEST(Quality, JointBeyondItsRangeIsMeasuredAndLost) {
  Model m = test_models::chain_model();
  m.joints[2].range = {{{0.0, 0.5}}};                                 // revolute j2: pose has 0.9 rad
  m.joints[0].range = {{{-1.0, 1.0}}, {{-1.0, 1.0}}, {{-0.2, 0.2}}};  // spherical j0: twist 0.5 rad
  JointAngles a = zero_angles(m);
  a.root_rotation = euler::to_matrix(Vec3(0.2, -0.1, 0.4));
  a.angles[0] = {0.0, 0.0, 0.5};
  a.angles[1] = {0.6, 0.3};
  a.angles[2] = {0.9};
  const Pose pose = forward_kinematics(m, a);
  const PointSet pts = voxelize(m, pose, 0.004).to_points();
  const LimitExcess e = limit_excess(m, pose);
  // j2: 0.4 rad over × segment c's length 0.05 m = 0.02 m; j0's twist: 0.3 rad ×
  // segment a's width (middle half extent 0.015 m) = 0.0045 m. The worst is j2.
  EXPECT_EQ(e.joint, 2);
  EXPECT_EQ(e.dof, 0);
  EXPECT_NEAR(e.angle, 0.4, 1e-6);
  EXPECT_NEAR(e.displacement, 0.02, 1e-6);
  LostRule rule;
  rule.max_limit_displacement = 0.01;
  const FitQuality q = fit_quality(m, pts, pose, report_for(pts), rule);
  EXPECT_GT(q.explained, 0.99);  // the data agree: only the limit says lost
  EXPECT_TRUE(q.lost);
  EXPECT_NE(q.lost_reason.find("joint 'j2'"), std::string::npos) << q.lost_reason;
  EXPECT_NE(q.lost_reason.find("beyond its range"), std::string::npos) << q.lost_reason;
  rule.max_limit_displacement = 0.03;
  EXPECT_FALSE(fit_quality(m, pts, pose, report_for(pts), rule).lost);
  rule.max_limit_displacement = 0;  // not judged
  EXPECT_FALSE(fit_quality(m, pts, pose, report_for(pts), rule).lost);
  // Within every range: no excess.
  m.joints[2].range = {{{0.0, 1.0}}};
  m.joints[0].range.clear();
  EXPECT_EQ(limit_excess(m, pose).joint, -1);
  LostRule negative;
  negative.max_limit_displacement = -1;
  EXPECT_FALSE(negative.validate().empty());
}
