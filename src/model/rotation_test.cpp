#include <kcgmm/core/rotation.hpp>

#include <gtest/gtest.h>

#include <random>

using namespace kcgmm;

namespace {
Vec3 random_vector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return Vec3(u(rng), u(rng), u(rng));
}
}  // namespace

TEST(Rotation, EulerMatchesProductOfElementaryRotations) {
  const Vec3 t(0.3, -0.7, 1.9);
  const Mat3 expected = so3::axis_angle(Vec3::UnitZ(), t.z()) * so3::axis_angle(Vec3::UnitY(), t.y()) *
                        so3::axis_angle(Vec3::UnitX(), t.x());
  EXPECT_LT((euler::to_matrix(t) - expected).norm(), 1e-14);
}

TEST(Rotation, EulerRoundTripAwayFromGimbalLock) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-M_PI, M_PI), v(-1.5, 1.5);
  for (int k = 0; k < 1000; ++k) {
    const Vec3 t(u(rng), v(rng), u(rng));
    EXPECT_LT((euler::from_matrix(euler::to_matrix(t)) - t).norm(), 1e-9);
  }
}

TEST(Rotation, EulerFromMatrixReproducesMatrixAtGimbalLock) {
  const Mat3 R = euler::to_matrix(Vec3(0.4, M_PI / 2, -0.9));
  EXPECT_LT((euler::to_matrix(euler::from_matrix(R)) - R).norm(), 1e-9);
}

TEST(Rotation, EulerDerivativesMatchFiniteDifferences) {
  const Vec3 t(0.3, -0.4, 0.8);
  const auto d = euler::derivatives(t);
  const double h = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Vec3 tp = t, tm = t;
    tp[k] += h;
    tm[k] -= h;
    const Mat3 fd = (euler::to_matrix(tp) - euler::to_matrix(tm)) / (2 * h);
    EXPECT_LT((fd - d[k]).norm(), 1e-8) << "angle " << k;
  }
}

TEST(Rotation, ExpLogRoundTripIncludingNearPi) {
  std::mt19937 rng(2);
  for (int k = 0; k < 1000; ++k) {
    Vec3 w = random_vector(rng, 1.0);
    const double angle = (k % 3 == 0) ? M_PI - 1e-7 * (k % 7) : std::uniform_real_distribution<double>(0, 3.1)(rng);
    w = w.normalized() * angle;
    const Mat3 R = so3::exp(w);
    EXPECT_TRUE(so3::is_rotation(R, 1e-12));
    EXPECT_LT((so3::exp(so3::log(R)) - R).norm(), 1e-7) << "angle " << angle;
  }
  EXPECT_LT(so3::log(Mat3::Identity()).norm(), 1e-15);
}

TEST(Rotation, HatVeeAreInverseAndHatIsCrossProduct) {
  const Vec3 w(1, -2, 3), v(0.5, 0.25, -1);
  EXPECT_LT((so3::vee(so3::hat(w)) - w).norm(), 1e-15);
  EXPECT_LT((so3::hat(w) * v - w.cross(v)).norm(), 1e-15);
}

TEST(Rotation, GeodesicAngleOfKnownRotation) {
  const Mat3 A = euler::to_matrix(Vec3(0.2, 0.1, -0.3));
  const Mat3 B = A * so3::axis_angle(Vec3(1, 1, 0), 30 * M_PI / 180);
  EXPECT_NEAR(so3::geodesic_angle(A, B) * 180 / M_PI, 30.0, 1e-9);
  EXPECT_NEAR(so3::geodesic_angle(B, A) * 180 / M_PI, 30.0, 1e-9);
}

TEST(Rotation, ProjectReturnsNearestRotation) {
  const Mat3 R = euler::to_matrix(Vec3(0.5, 0.2, 0.1));
  const Mat3 noisy = R + 1e-3 * Mat3::Ones();
  const Mat3 P = so3::project(noisy);
  EXPECT_TRUE(so3::is_rotation(P, 1e-12));
  EXPECT_LT((P - R).norm(), 3e-3);
}
