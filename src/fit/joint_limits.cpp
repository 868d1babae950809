#include "fit/joint_limits.hpp"

#include "fit/constraints.hpp"

#include <kcgmm/core/kinematics.hpp>
#include <kcgmm/core/rotation.hpp>

#include <cmath>
#include <numbers>

namespace kcgmm {

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// The excess of every ranged angle of joint J at relative rotation R.
std::vector<double> excesses(const Joint& J, const Mat3& R) {
  const std::vector<double> a = joint_angles(J, R);
  std::vector<double> e(J.range.size(), 0.0);
  for (std::size_t k = 0; k < J.range.size() && k < a.size(); ++k)
    e[k] = range_excess(a[k], J.range[k][0], J.range[k][1]);
  return e;
}

}  // namespace

double range_excess(double angle, double lo, double hi) {
  if (hi - lo >= kTwoPi) return 0.0;
  // Angle relative to the range's start, in [0, 2π).
  double t = std::fmod(angle - lo, kTwoPi);
  if (t < 0) t += kTwoPi;
  const double width = hi - lo;
  if (t <= width) return 0.0;
  const double above = t - width;   // past hi
  const double below = kTwoPi - t;  // short of lo (going backwards)
  return above <= below ? above : -below;
}

std::vector<LimitConstraint> limit_terms(const Joint& J, const Mat3& R_head, const Mat3& R_tail, double sigma) {
  std::vector<LimitConstraint> out;
  if (!(sigma > 0) || J.range.empty()) return out;
  const std::vector<double> e = excesses(J, R_head.transpose() * R_tail);
  for (std::size_t k = 0; k < e.size(); ++k)
    if (e[k] != 0.0) out.emplace_back(J, R_head, R_tail, static_cast<int>(k), e[k], sigma);
  return out;
}

ConstraintJacobians<1> LimitConstraint::jacobians() const {
  // ∂e_k/∂ω_tail for R = R_headᵀ R_tail ← R exp(ω̂) (e_k moves with θ_k on
  // either side of the range). The head's follows: R_head exp(ω̂) gives
  // exp(−ω̂) R = R exp(−(Rᵀω)^), so ∂e/∂ω_head = −R ∂e/∂ω_tail.
  ConstraintJacobians<1> out;
  out.mu_head.setZero();
  out.mu_tail.setZero();
  const Mat3 R = Rh.transpose() * Rt;
  Vec3 tail = Vec3::Zero();
  bool analytic = false;
  if (J.type == JointType::spherical) {
    // R = Rz Ry Rx (euler::from_matrix): Rᵀ ∂R/∂θ = [e_x, Rxᵀ e_y, (Ry Rx)ᵀ e_z]^,
    // so ω = E dθ and ∂θ_k/∂ω is row k of E⁻¹ (singular only at gimbal lock).
    const Vec3 t = euler::from_matrix(R);
    const Mat3 Rx = so3::axis_angle(Vec3::UnitX(), t.x()), Ry = so3::axis_angle(Vec3::UnitY(), t.y());
    Mat3 E;
    E.col(0) = Vec3::UnitX();
    E.col(1) = Rx.transpose() * Vec3::UnitY();
    E.col(2) = (Ry * Rx).transpose() * Vec3::UnitZ();
    if (std::abs(E.determinant()) > 1e-6) {  // |det E| = cos θy
      tail = E.inverse().row(k).transpose();
      analytic = true;
    }
  }
  if (!analytic) {
    // Central differences in the tail's increments R exp(±h e_d).
    constexpr double step = 1e-6;
    for (int c = 0; c < 3; ++c) {
      Vec3 w = Vec3::Zero();
      w[c] = step;
      // Across a wrap of the angle the difference is meaningless: treat as 0.
      const double diff = excesses(J, R * so3::exp(w))[k] - excesses(J, R * so3::exp(-w))[k];
      tail(c) = std::abs(diff) < 1e-2 ? diff / (2 * step) : 0.0;
    }
  }
  out.omega_tail = tail.transpose();
  out.omega_head = -(R * tail).transpose();
  return out;
}

WhitenedResidual<1> LimitConstraint::whitened() const {
  const ConstraintJacobians<1> Jc = jacobians();
  WhitenedResidual<1> out;
  out.r = ConstraintVector<1>(e / sigma_);
  out.J_head.setZero();
  out.J_tail.setZero();
  for (int c = 0; c < 3; ++c) {
    out.J_head(3 + c) = Jc.omega_head(c) / sigma_;
    out.J_tail(3 + c) = Jc.omega_tail(c) / sigma_;
  }
  return out;
}

double joint_limit_log_prior(const Model& model, const Pose& pose, double sigma) {
  double total = 0;
  for_each_constraint(model, pose, {.weight = 0, .limit_sigma = sigma},
                      [&](int, const auto& c) { total += c.log_density(); });
  return total;
}

}  // namespace kcgmm
