// Per-component sufficient statistics of one E-step (eq. 9 reduced):
//   N_i = Σ_n α_{n,i},  s_i = Σ_n α_{n,i} y_n,  S_i = Σ_n α_{n,i} y_n y_nᵀ.
// Every M-step reads only these (NOTES.md on eq. 19–20), never the voxels.
#pragma once

#include <kcgmm/core/rotation.hpp>

#include <vector>

namespace kcgmm {

struct ComponentStatistics {
  double N = 0;
  Vec3 s = Vec3::Zero();
  Mat3 S = Mat3::Zero();

  // Σ_n α (y − μ)(y − μ)ᵀ: the weighted scatter about μ.
  Mat3 scatter_about(const Vec3& mu) const {
    return S - s * mu.transpose() - mu * s.transpose() + N * mu * mu.transpose();
  }
};

struct SufficientStatistics {
  std::vector<ComponentStatistics> components;
  double log_likelihood = 0;  // Σ_n ln Σ_i π_i N(y_n | μ_i, Σ_i) (+ w/V inside the ln with the outlier)
  double outlier_N = 0;       // Σ_n α_{n,0}: the outlier component's share (0 when off)
  std::size_t num_points = 0;
};

}  // namespace kcgmm
