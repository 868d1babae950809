#include "model/testing.hpp"

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/pose.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace kcgmm;

namespace {
JointAngles random_angles(const Model& m, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  JointAngles q = zero_angles(m);
  q.root_rotation = euler::to_matrix(Vec3(u(rng), u(rng), u(rng)));
  q.root_center = Vec3(u(rng), u(rng), u(rng));
  for (auto& a : q.angles)
    for (auto& x : a) x = u(rng);
  return q;
}
}  // namespace

TEST(Kinematics, ForwardKinematicsSatisfiesEveryConstraintExactly) {
  const Model m = test_models::chain_model();
  std::mt19937 rng(3);
  for (int k = 0; k < 100; ++k) {
    const Pose p = forward_kinematics(m, random_angles(m, rng));
    for (const Joint& J : m.joints) {
      const auto& h = p.components[J.head];
      const auto& t = p.components[J.tail];
      EXPECT_LT((h.mu + h.R * J.a_head - t.mu - t.R * J.a_tail).norm(), 1e-12);  // c_s
      if (J.type == JointType::hardy_spicer) {
        EXPECT_LT(std::abs((h.R * J.q_head).dot(t.R * J.q_tail)), 1e-12);
      }
      if (J.type == JointType::revolute) {
        EXPECT_LT((h.R * J.q_head - t.R * J.q_tail).norm(), 1e-12);
      }
    }
  }
}

TEST(Kinematics, JointAnglesInvertForwardKinematics) {
  const Model m = test_models::chain_model();
  std::mt19937 rng(4);
  for (int k = 0; k < 100; ++k) {
    const JointAngles q = random_angles(m, rng);
    const JointAngles back = joint_angles(m, forward_kinematics(m, q));
    EXPECT_LT((back.root_rotation - q.root_rotation).norm(), 1e-12);
    EXPECT_LT((back.root_center - q.root_center).norm(), 1e-12);
    for (int j = 0; j < m.num_joints(); ++j)
      for (std::size_t d = 0; d < q.angles[j].size(); ++d)
        EXPECT_NEAR(back.angles[j][d], q.angles[j][d], 1e-9) << "joint " << j << " dof " << d;
  }
}

TEST(Kinematics, RestPoseJointsCoincideAndSitesAreOnSegments) {
  const Model m = test_models::chain_model();
  const Pose p = rest_pose(m);
  const auto points = named_points(m, p);
  // In the chain every joint sits at the top of its head segment.
  EXPECT_LT((points.at("j0") - Vec3(0.1, -0.2, 0.35)).norm(), 1e-12);
  EXPECT_LT((points.at("tip") - (m.rest_centers[3] + Vec3(0, 0, 0.025))).norm(), 1e-12);
  double total = 0;
  for (const auto& c : p.components) total += c.pi;
  EXPECT_NEAR(total, 1.0, 1e-12);
}

TEST(Shape, SecondMomentsMatchMonteCarloOfUniformSolid) {
  std::mt19937 rng(5);
  for (ShapeType type : {ShapeType::cylinder, ShapeType::ellipsoid, ShapeType::box}) {
    Shape s;
    s.type = type;
    s.axis = 1;
    s.half_extents = Vec3(0.02, 0.05, 0.01);
    std::uniform_real_distribution<double> u(-1, 1);
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (int k = 0; k < 400000; ++k) {
      const Vec3 p = Vec3(u(rng), u(rng), u(rng)).cwiseProduct(s.half_extents);
      if (!s.contains(p)) continue;
      sum += p.cwiseProduct(p);
      ++n;
    }
    const Vec3 mc = sum / n;
    const Vec3 exact = s.second_moments();
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(mc[a] / exact[a], 1.0, 0.01) << "shape " << int(type) << " axis " << a;
    EXPECT_NEAR(double(n) / 400000 * 8 * s.half_extents.prod() / s.volume(), 1.0, 0.01);
  }
}
