// Rotations: the paper's Euler angles and the SO(3) vocabulary used for updates.
//
// The paper (eq. 5) parameterises a component's orientation by Euler angles
// θ = (θx, θy, θz) about the axes of the world frame, composed as
//     R(θ) = Rz(θz) Ry(θy) Rx(θx) = exp(ẑθz) exp(ŷθy) exp(x̂θx).
// The paper's M-step ascends the gradient in θ; our default M-step instead
// updates on the manifold, R ← R exp(ω̂) with ω ∈ R³ in the component's own frame
// (a right perturbation), which has no gimbal lock.
//
// Names follow Sophus/manif: hat (R³ → so(3)), vee (so(3) → R³), exp, log.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace kcgmm {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

namespace so3 {

// ω̂: the skew-symmetric matrix with ω̂ v = ω × v.
Mat3 hat(const Vec3& omega);
// Inverse of hat for a skew-symmetric matrix.
Vec3 vee(const Mat3& omega_hat);
// Rodrigues' formula; exact near ω = 0.
Mat3 exp(const Vec3& omega);
// Rotation vector of R, angle in [0, π]; R must be a rotation.
Vec3 log(const Mat3& R);
// Rotation by `angle` radians about the unit `axis`.
Mat3 axis_angle(const Vec3& axis, double angle);
// Geodesic distance between two rotations: the angle of Aᵀ B, in radians, [0, π].
double geodesic_angle(const Mat3& A, const Mat3& B);
// The nearest rotation (in Frobenius norm) to a 3×3 matrix (SVD projection).
Mat3 project(const Mat3& M);
// Max |RᵀR − I| and |det R − 1| small: R is a rotation within `tolerance`.
bool is_rotation(const Mat3& R, double tolerance = 1e-6);

}  // namespace so3

namespace euler {

// R(θ) = Rz(θz) Ry(θy) Rx(θx), θ = (θx, θy, θz) in radians (eq. 5).
Mat3 to_matrix(const Vec3& theta);
// One θ with to_matrix(θ) = R; θy in [−π/2, π/2]. At gimbal lock (|θy| = π/2)
// θx is set to 0.
Vec3 from_matrix(const Mat3& R);
// ∂R/∂θx, ∂R/∂θy, ∂R/∂θz at θ (the factors of eq. 20 and 22–26).
std::array<Mat3, 3> derivatives(const Vec3& theta);

}  // namespace euler

}  // namespace kcgmm
