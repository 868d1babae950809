// Joint range-of-motion limits: the excess on the circle, the Jacobians against
// finite differences of the prior, and the default M-step pulling a pose back
// into range.
#include "fit/joint_limits.hpp"
#include "fit/constraints.hpp"
#include "fit/e_step.hpp"
#include "fit/fit_testing.hpp"
#include "fit/m_steps.hpp"

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/model_file.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

using namespace kcgmm;

namespace {

constexpr double kDeg = std::numbers::pi / 180;

// The active limit terms as for_each_constraint hands them to the M-step.
struct LimitResidual {
  int joint = -1, head = -1, tail = -1;
  double r = 0;                                // e_k / σ_lim
  Eigen::Matrix<double, 1, 3> J_head, J_tail;  // ∂r/∂ω_head, ∂r/∂ω_tail
};

std::vector<LimitResidual> joint_limit_residuals(const Model& model, const Pose& pose, double sigma) {
  std::vector<LimitResidual> out;
  for_each_constraint(model, pose, {.limit_sigma = sigma}, [&](int j, const auto& c) {
    if constexpr (std::decay_t<decltype(c)>::kinematic) {
      ADD_FAILURE() << "weight 0 visits no joint constraint";
    } else {
      const WhitenedResidual<1> w = c.whitened();
      out.push_back(
          {j, c.head(), c.tail(), w.r[0], w.J_head.template rightCols<3>(), w.J_tail.template rightCols<3>()});
      EXPECT_EQ(w.J_head.template leftCols<3>().norm() + w.J_tail.template leftCols<3>().norm(), 0.0);  // no ∂/∂μ
    }
  });
  return out;
}

TEST(JointLimits, ExcessIsZeroInsideAndTheSignedDistanceToTheNearestEndOutside) {
  EXPECT_EQ(range_excess(0.0, -1.0, 1.0), 0.0);
  EXPECT_EQ(range_excess(1.0, -1.0, 1.0), 0.0);
  EXPECT_NEAR(range_excess(1.3, -1.0, 1.0), 0.3, 1e-12);
  EXPECT_NEAR(range_excess(-1.2, -1.0, 1.0), -0.2, 1e-12);
  // [-170°, 60°]: 170° is 110° past 60° but only 20° short of -170° (= 190°).
  EXPECT_NEAR(range_excess(170 * kDeg, -170 * kDeg, 60 * kDeg), -20 * kDeg, 1e-12);
  EXPECT_NEAR(range_excess(100 * kDeg, -170 * kDeg, 60 * kDeg), 40 * kDeg, 1e-12);
  EXPECT_NEAR(range_excess(-175 * kDeg, -170 * kDeg, 60 * kDeg), -5 * kDeg, 1e-12);
  // A full circle never limits.
  EXPECT_EQ(range_excess(3.0, -std::numbers::pi, std::numbers::pi), 0.0);
}

// The body model with its left shoulder swung 40° past its backward limit and
// the left elbow hyper-extended by 15°.
Pose out_of_range_body(const Model& body) {
  JointAngles q = zero_angles(body);
  const int shoulder = body.joint_index("left_shoulder"), elbow = body.joint_index("left_elbow");
  q.angles[shoulder] = {body.joints[shoulder].range[0][1] + 40 * kDeg, 0.1, 0.1};
  q.angles[elbow] = {body.joints[elbow].range[0][0] - 15 * kDeg};
  return forward_kinematics(body, q);
}

TEST(JointLimits, PriorIsZeroWithinRangeAndQuadraticOutside) {
  const Model body = resolve_model("body");
  EXPECT_EQ(joint_limit_log_prior(body, rest_pose(body), 0.035), 0.0);
  const Pose p = out_of_range_body(body);
  const double sigma = 0.035;
  const double expected = -0.5 * (std::pow(40 * kDeg / sigma, 2) + std::pow(15 * kDeg / sigma, 2));
  EXPECT_NEAR(joint_limit_log_prior(body, p, sigma), expected, 1e-6 * std::abs(expected));
  EXPECT_EQ(joint_limit_log_prior(body, p, 0.0), 0.0);  // off
  EXPECT_EQ(joint_limit_residuals(body, p, sigma).size(), 2u);
}

// Every residual's ∂/∂ω of head and tail against central differences of the
// residual itself.
void expect_jacobians_match_finite_differences(const Model& body, const Pose& p, double sigma,
                                               std::size_t expected_residuals) {
  const auto residuals = joint_limit_residuals(body, p, sigma);
  ASSERT_EQ(residuals.size(), expected_residuals);
  const double h = 1e-5;
  for (const LimitResidual& L : residuals) {
    for (int side = 0; side < 2; ++side)
      for (int c = 0; c < 3; ++c) {
        Vec3 w = Vec3::Zero();
        w[c] = h;
        Pose a = p, b = p;
        const int seg = side == 0 ? L.head : L.tail;
        a.components[seg].R = a.components[seg].R * so3::exp(w);
        b.components[seg].R = b.components[seg].R * so3::exp(-w);
        auto find = [&](const Pose& q) {
          for (const LimitResidual& r : joint_limit_residuals(body, q, sigma))
            if (r.joint == L.joint && std::abs(r.r - L.r) < 0.1) return r.r;
          ADD_FAILURE() << "residual vanished";
          return 0.0;
        };
        const double fd = (find(a) - find(b)) / (2 * h);
        const double analytic = side == 0 ? L.J_head(c) : L.J_tail(c);
        EXPECT_NEAR(analytic, fd, 1e-4 * std::max(1.0, std::abs(fd)))
            << "joint " << L.joint << " side " << side << " axis " << c;
      }
  }
}

TEST(JointLimits, JacobiansMatchFiniteDifferencesOfTheResidual) {
  const Model body = resolve_model("body");
  expect_jacobians_match_finite_differences(body, out_of_range_body(body), 0.05, 2);
}

// A spherical joint's three Euler angles, each beyond its range (the closed
// form of joint_limits.cpp), on a joint whose head is not the root.
TEST(JointLimits, SphericalJacobiansMatchFiniteDifferencesOnEveryAngle) {
  const Model body = resolve_model("body");
  JointAngles q = zero_angles(body);
  const int shoulder = body.joint_index("right_shoulder"), wrist = body.joint_index("right_wrist");
  const auto& r = body.joints[shoulder].range;
  q.angles[shoulder] = {r[0][1] + 0.3, r[1][0] - 0.2, r[2][1] + 0.25};
  const auto& rw = body.joints[wrist].range;
  q.angles[wrist] = {rw[0][0] - 0.2, rw[1][1] + 0.15, rw[2][0] - 0.1};
  q.root_rotation = so3::axis_angle(Vec3(0.3, -0.5, 0.8).normalized(), 0.7);
  expect_jacobians_match_finite_differences(body, forward_kinematics(body, q), 0.05, 6);
}

TEST(JointLimits, DefaultMStepPullsAnOutOfRangePoseBackWhileThePaperOneDoesNot) {
  // Sparse data (10 points a segment) drawn from the out-of-range pose itself:
  // without limits the M-step has no reason to move; with them the two joints
  // move most of the way back into range.
  const Model body = resolve_model("body");
  const Pose truth = out_of_range_body(body);
  const PointSet points = test_models::sample_pose(body, truth, 10, 3);
  const SufficientStatistics st = e_step(body, points, truth, 1);
  EmOptions off;
  off.joint_limit_sigma = 0;
  EmOptions on;
  on.joint_limit_sigma = 0.035;
  on.gauss_newton_steps = 20;
  Pose a = truth, b = truth;
  gauss_newton_m_step(body, st, a, off);
  gauss_newton_m_step(body, st, b, on);
  const double before = joint_limit_log_prior(body, truth, 0.035);
  EXPECT_LT(before, -100);
  EXPECT_LT(joint_limit_log_prior(body, a, 0.035), 0.9 * before);  // the data alone: small change
  EXPECT_GT(joint_limit_log_prior(body, b, 0.035), 0.1 * before);  // limits: most of the excess gone
  // The paper's M-step ignores the option.
  EmOptions paper = on;
  paper.m_step = MStep::paper;
  EXPECT_EQ(paper.effective_joint_limit_sigma(), 0.0);
}

}  // namespace
