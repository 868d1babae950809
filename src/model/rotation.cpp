#include <kcgmm/core/rotation.hpp>

#include <Eigen/SVD>
#include <cmath>

namespace kcgmm {
namespace so3 {

Mat3 hat(const Vec3& w) {
  Mat3 m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

Vec3 vee(const Mat3& m) { return Vec3(m(2, 1), m(0, 2), m(1, 0)); }

Mat3 exp(const Vec3& w) {
  const double theta2 = w.squaredNorm();
  const Mat3 W = hat(w);
  double a, b;  // R = I + a W + b W²
  if (theta2 < 1e-12) {
    a = 1.0 - theta2 / 6.0;
    b = 0.5 - theta2 / 24.0;
  } else {
    const double theta = std::sqrt(theta2);
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta2;
  }
  return Mat3::Identity() + a * W + b * W * W;
}

Vec3 log(const Mat3& R) {
  const Vec3 v = vee(R - R.transpose());  // 2 sin θ · axis
  const double s = 0.5 * v.norm(), c = 0.5 * (R.trace() - 1.0);
  const double theta = std::atan2(s, c);  // accurate over all of [0, π]
  if (theta < 1e-6) return 0.5 * v * (1.0 + theta * theta / 6.0);
  if (s > 1e-9) return theta / s * 0.5 * v;
  // θ = π (to machine precision): axis from the symmetric part, R + I = 2 a aᵀ.
  const Mat3 B = 0.5 * (R + Mat3::Identity());
  int k;
  B.diagonal().maxCoeff(&k);
  Vec3 axis = B.col(k) / std::sqrt(std::max(B(k, k), 1e-300));
  return theta * axis.normalized();
}

Mat3 axis_angle(const Vec3& axis, double angle) { return exp(axis.normalized() * angle); }

double geodesic_angle(const Mat3& A, const Mat3& B) { return log(A.transpose() * B).norm(); }

Mat3 project(const Mat3& M) {
  Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 U = svd.matrixU();
  const Mat3 V = svd.matrixV();
  if ((U * V.transpose()).determinant() < 0) U.col(2) = -U.col(2);
  return U * V.transpose();
}

bool is_rotation(const Mat3& R, double tolerance) {
  if (!R.allFinite()) return false;
  return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() <= tolerance &&
         std::abs(R.determinant() - 1.0) <= tolerance;
}

}  // namespace so3

namespace euler {

namespace {
Mat3 rot_x(double t) {
  Mat3 m;
  m << 1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t);
  return m;
}
Mat3 rot_y(double t) {
  Mat3 m;
  m << std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t);
  return m;
}
Mat3 rot_z(double t) {
  Mat3 m;
  m << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  return m;
}
}  // namespace

Mat3 to_matrix(const Vec3& t) { return rot_z(t.z()) * rot_y(t.y()) * rot_x(t.x()); }

Vec3 from_matrix(const Mat3& R) {
  // R = Rz Ry Rx: R(2,0) = −sin θy, R(2,1) = cos θy sin θx, R(0,0) = cos θz cos θy.
  const double sy = std::clamp(-R(2, 0), -1.0, 1.0);
  const double cy = std::sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2));
  if (cy > 1e-9) {
    return Vec3(std::atan2(R(2, 1), R(2, 2)), std::atan2(sy, cy), std::atan2(R(1, 0), R(0, 0)));
  }
  // Gimbal lock: only θz − θx (or θz + θx) is determined; take θx = 0.
  return Vec3(0.0, std::atan2(sy, cy), std::atan2(-R(0, 1), R(1, 1)));
}

std::array<Mat3, 3> derivatives(const Vec3& t) {
  const Mat3 Rx = rot_x(t.x()), Ry = rot_y(t.y()), Rz = rot_z(t.z());
  const Mat3 X = so3::hat(Vec3::UnitX()), Y = so3::hat(Vec3::UnitY()), Z = so3::hat(Vec3::UnitZ());
  // d/dθ exp(âθ) = â exp(âθ).
  return {Rz * Ry * X * Rx, Rz * Y * Ry * Rx, Z * Rz * Ry * Rx};
}

}  // namespace euler
}  // namespace kcgmm
