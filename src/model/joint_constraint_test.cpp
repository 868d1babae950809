// One test, stamped over every joint constraint type (Sophus/manif style): at
// random poses and random joint geometry, the residual against the paper's
// equation written out independently, and ∂c/∂μ, ∂c/∂ω (right perturbations)
// and the Euler Jacobian ∂c/∂θ against central finite differences; the
// whitened residual, information and log-density against their definitions.
#include "model/hardy_spicer_joint.hpp"
#include "model/revolute_joint.hpp"
#include "model/spherical_joint.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

using namespace kcgmm;

namespace {

// The paper's equations, written from eq. 2–4 without the headers' code.
Eigen::VectorXd reference_residual(JointType type, const Joint& J, const ComponentState& i, const ComponentState& m) {
  switch (type) {
    case JointType::spherical: {  // eq. 2: the joint's point seen from both ends
      const Vec3 from_head = i.mu + i.R * J.a_head, from_tail = m.mu + m.R * J.a_tail;
      return from_head - from_tail;
    }
    case JointType::hardy_spicer: {  // eq. 3: cosine of the angle between the world axes
      Eigen::VectorXd c(1);
      const Vec3 u = i.R * J.q_head, v = m.R * J.q_tail;
      c[0] = u.x() * v.x() + u.y() * v.y() + u.z() * v.z();
      return c;
    }
    case JointType::revolute:  // eq. 4
      return i.R * J.q_head - m.R * J.q_tail;
  }
  return {};
}

struct Sample {
  Joint joint;
  Vec3 theta_head, theta_tail;  // Euler angles of the two states
  ComponentState head, tail;
  double w = 1;
};

Sample random_sample(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  auto vec = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  Sample s;
  s.joint.head = 0;
  s.joint.tail = 1;
  s.joint.a_head = 0.1 * vec();
  s.joint.a_tail = 0.1 * vec();
  s.joint.q_head = vec().normalized();
  s.joint.q_tail = vec().normalized();
  s.joint.sigma_position = 1e-3 * (1.5 + u(rng));
  s.joint.sigma_axis = 0.02 * (1.5 + u(rng));
  // θy kept away from ±π/2 (gimbal lock) so that Euler differences are smooth.
  s.theta_head = Vec3(3.0 * u(rng), 1.2 * u(rng), 3.0 * u(rng));
  s.theta_tail = Vec3(3.0 * u(rng), 1.2 * u(rng), 3.0 * u(rng));
  s.head.R = euler::to_matrix(s.theta_head);
  s.tail.R = euler::to_matrix(s.theta_tail);
  s.head.mu = vec();
  s.tail.mu = s.head.mu + 0.2 * vec();
  s.w = 0.5 + u(rng) * 0.4;
  return s;
}

constexpr double kStep = 1e-6;
constexpr double kTolerance = 1e-7;  // central differences at h = 1e-6 on O(1) functions

template <class C>
class JointConstraintTest : public ::testing::Test {};

using ConstraintTypes =
    ::testing::Types<spherical_joint::Constraint, hardy_spicer_joint::Constraint, revolute_joint::Constraint>;
TYPED_TEST_SUITE(JointConstraintTest, ConstraintTypes);

TYPED_TEST(JointConstraintTest, ResidualIsThePapersEquation) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Sample s = random_sample(rng);
    s.joint.type = TypeParam::type;
    const TypeParam c(s.joint, s.head, s.tail, s.w);
    const Eigen::VectorXd expected = reference_residual(TypeParam::type, s.joint, s.head, s.tail);
    ASSERT_EQ(expected.size(), TypeParam::dim);
    EXPECT_LT((Eigen::VectorXd(c.residual()) - expected).norm(), 1e-12) << "trial " << trial;
    EXPECT_EQ(c.head(), 0);
    EXPECT_EQ(c.tail(), 1);
  }
}

TYPED_TEST(JointConstraintTest, MeanAndRotationJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    const Sample s = random_sample(rng);
    const TypeParam c(s.joint, s.head, s.tail, s.w);
    const auto Jc = c.jacobians();
    // f(head, tail) evaluated through a fresh constraint at perturbed states.
    auto residual = [&](const ComponentState& h, const ComponentState& t) {
      return Eigen::VectorXd(TypeParam(s.joint, h, t, s.w).residual());
    };
    for (int k = 0; k < 3; ++k) {
      for (int side = 0; side < 2; ++side) {
        ComponentState hp = s.head, hm = s.head, tp = s.tail, tm = s.tail;
        ComponentState& plus = side == 0 ? hp : tp;
        ComponentState& minus = side == 0 ? hm : tm;
        plus.mu[k] += kStep;
        minus.mu[k] -= kStep;
        const Eigen::VectorXd d_mu = (residual(hp, tp) - residual(hm, tm)) / (2 * kStep);
        const Eigen::VectorXd J_mu = side == 0 ? Jc.mu_head.col(k) : Jc.mu_tail.col(k);
        EXPECT_LT((d_mu - J_mu).norm(), kTolerance) << "trial " << trial << " side " << side << " mu " << k;

        hp = hm = s.head;
        tp = tm = s.tail;
        plus.R = plus.R * so3::exp(kStep * Vec3::Unit(k));
        minus.R = minus.R * so3::exp(-kStep * Vec3::Unit(k));
        const Eigen::VectorXd d_omega = (residual(hp, tp) - residual(hm, tm)) / (2 * kStep);
        const Eigen::VectorXd J_omega = side == 0 ? Jc.omega_head.col(k) : Jc.omega_tail.col(k);
        EXPECT_LT((d_omega - J_omega).norm(), kTolerance) << "trial " << trial << " side " << side << " omega " << k;
      }
    }
  }
}

TYPED_TEST(JointConstraintTest, EulerJacobianMatchesFiniteDifferencesInTheAngles) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    const Sample s = random_sample(rng);
    const TypeParam c(s.joint, s.head, s.tail, s.w);
    const auto E = c.euler_jacobians(euler::derivatives(s.theta_head), euler::derivatives(s.theta_tail));
    for (int k = 0; k < 3; ++k) {
      for (int side = 0; side < 2; ++side) {
        Vec3 theta_plus = side == 0 ? s.theta_head : s.theta_tail, theta_minus = theta_plus;
        theta_plus[k] += kStep;
        theta_minus[k] -= kStep;
        ComponentState hp = s.head, hm = s.head, tp = s.tail, tm = s.tail;
        (side == 0 ? hp : tp).R = euler::to_matrix(theta_plus);
        (side == 0 ? hm : tm).R = euler::to_matrix(theta_minus);
        const Eigen::VectorXd fd = (Eigen::VectorXd(TypeParam(s.joint, hp, tp, s.w).residual()) -
                                    Eigen::VectorXd(TypeParam(s.joint, hm, tm, s.w).residual())) /
                                   (2 * kStep);
        const Eigen::VectorXd analytic = side == 0 ? E.head.col(k) : E.tail.col(k);
        EXPECT_LT((fd - analytic).norm(), kTolerance) << "trial " << trial << " side " << side << " theta " << k;
      }
    }
  }
}

TYPED_TEST(JointConstraintTest, WhitenedResidualInformationAndDensityFollowTheirDefinitions) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 10; ++trial) {
    const Sample s = random_sample(rng);
    const TypeParam c(s.joint, s.head, s.tail, s.w);
    const double sigma = TypeParam::type == JointType::spherical ? s.joint.sigma_position : s.joint.sigma_axis;
    EXPECT_EQ(c.sigma(), sigma);
    EXPECT_NEAR(c.information(), s.w / (sigma * sigma), 1e-9 * c.information());
    const double scale = std::sqrt(s.w) / sigma;
    const auto r = c.whitened();
    const auto Jc = c.jacobians();
    EXPECT_LT((r.r - scale * c.residual()).norm(), 1e-9 * std::max(1.0, r.r.norm()));
    EXPECT_LT((r.J_head.template leftCols<3>() - scale * Jc.mu_head).norm(), 1e-9 * scale);
    EXPECT_LT((r.J_head.template rightCols<3>() - scale * Jc.omega_head).norm(), 1e-9 * scale);
    EXPECT_LT((r.J_tail.template leftCols<3>() - scale * Jc.mu_tail).norm(), 1e-9 * scale);
    EXPECT_LT((r.J_tail.template rightCols<3>() - scale * Jc.omega_tail).norm(), 1e-9 * scale);
    // ln N(c; 0, σ²/w I_D) = −½ w‖c‖²/σ² − D/2 ln(2π σ²/w).
    const double D = TypeParam::dim, var = sigma * sigma / s.w;
    const double expected = -0.5 * c.residual().squaredNorm() / var - 0.5 * D * std::log(2 * std::numbers::pi * var);
    EXPECT_NEAR(c.log_density(), expected, 1e-9 * std::max(1.0, std::abs(expected)));
  }
}

}  // namespace
