// What every joint constraint offers (one interface, one file per joint type:
// spherical_joint.hpp, hardy_spicer_joint.hpp, revolute_joint.hpp).
//
// A constraint c (D = 1 or 3 rows) of joint J between its head component i and
// tail component m enters the prior as ln N(c; 0, σ²/w I_D), w the constraint
// weight (eq. 1, 6). Each constraint type is a small class built from
// (J, state_i, state_m, w) with the same members:
//   residual()            c itself
//   sigma()               σ (σ_s for c_s, σ_a for c_h and c_r)
//   information()         w/σ², the scalar of Σ_c⁻¹ = (w/σ²) I_D
//   whitened()            √w/σ · c, the least-squares residual, and its Jacobians
//                         with respect to (μ, ω) of the head and of the tail
//   log_density()         ln N(c; 0, σ²/w I_D), normalising constant included
//   jacobians()           ∂c/∂μ and ∂c/∂ω of both ends, for right perturbations
//                         R ← R exp(ω̂): ∂(R a)/∂ω = −R â
//   euler_jacobians(dR_i, dR_m)  ∂c/∂θ of both ends (eq. 22–26), given ∂R/∂θ_k
//                         from euler::derivatives
// fit/constraints.hpp's for_each_constraint visits them joint by joint.
#pragma once

#include <kcgmm/core/model.hpp>
#include <kcgmm/core/pose.hpp>

#include <array>
#include <cmath>
#include <numbers>

namespace kcgmm {

template <int D>
using ConstraintVector = Eigen::Matrix<double, D, 1>;

// ∂c/∂μ and ∂c/∂ω of the head (i) and of the tail (m), D×3 each.
template <int D>
struct ConstraintJacobians {
  Eigen::Matrix<double, D, 3> mu_head, omega_head, mu_tail, omega_tail;
};

// ∂c/∂θ (Euler ZYX angles) of the head and of the tail, D×3 each.
template <int D>
struct EulerJacobians {
  Eigen::Matrix<double, D, 3> head, tail;
};

// A whitened residual r with its Jacobians with respect to the 6 variables
// (μ, ω) of the head (J_head) and of the tail (J_tail).
template <int D>
struct WhitenedResidual {
  ConstraintVector<D> r;
  Eigen::Matrix<double, D, 6> J_head, J_tail;
};

// Column k: sign · ∂R/∂θ_k v, the Euler Jacobian of a rotated body-fixed vector
// R v (sign +1 on the head's side of a difference, −1 on the tail's).
inline Mat3 euler_jacobian(const Vec3& v, const std::array<Mat3, 3>& dR, double sign) {
  Mat3 J;
  for (int k = 0; k < 3; ++k) J.col(k) = sign * dR[k] * v;
  return J;
}

// ln N(x; 0, σ² I_d) with σ² = sigma²/w, from ‖x‖².
inline double log_gaussian(double squared_norm, double sigma, double w, int d) {
  const double var = sigma * sigma / w;
  return -0.5 * squared_norm / var - 0.5 * d * std::log(2.0 * std::numbers::pi * var);
}

// The members every constraint type shares, from its residual(), sigma() and
// jacobians() (CRTP: Derived is the constraint type, D its rows).
template <class Derived, int D>
class JointConstraint {
 public:
  static constexpr int dim = D;
  static constexpr bool kinematic = true;  // a joint constraint of the paper (not a limit)

  JointConstraint(const Joint& joint, const ComponentState& head, const ComponentState& tail, double w)
      : J(joint), h(head), t(tail), w_(w) {}

  int head() const { return J.head; }
  int tail() const { return J.tail; }
  const Joint& joint() const { return J; }

  double information() const { return w_ / (self().sigma() * self().sigma()); }
  double log_density() const { return log_gaussian(self().residual().squaredNorm(), self().sigma(), w_, D); }
  WhitenedResidual<D> whitened() const {
    const double s = std::sqrt(w_) / self().sigma();
    const ConstraintJacobians<D> Jc = self().jacobians();
    WhitenedResidual<D> out;
    out.J_head << Jc.mu_head, Jc.omega_head;
    out.J_tail << Jc.mu_tail, Jc.omega_tail;
    out.J_head *= s;
    out.J_tail *= s;
    out.r = s * self().residual();
    return out;
  }

 protected:
  const Joint& J;
  const ComponentState& h;
  const ComponentState& t;

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }
  double w_;
};

}  // namespace kcgmm
