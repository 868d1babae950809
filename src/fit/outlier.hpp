// The outlier component (beyond the paper; coherent point drift's w, Myronenko &
// Song 2010): one more mixture term, a uniform density 1/V over the frame's
// occupied box, so that ghost volumes of a visual hull and silhouette noise are
// explained by it instead of dragging segments. The mixture becomes
//   p(y) = w / V + (1 − w) Σ_i π_i N(y | μ_i, Σ_i),
// each real component's responsibility shrinks by the outlier's share, and the
// outlier's own responsibility sum N_0 = Σ_n α_{n,0} gives w's EM update
// w = N_0 / N (eq. 12 applied to the outlier, clamped to [kMinOutlierWeight,
// kMaxOutlierWeight]; the clamp is a constrained maximum of the concave
// N_0 ln w + (N − N_0) ln(1 − w), so EM still never lowers F).
#pragma once

#include <kcgmm/core/points.hpp>

#include <cmath>
#include <limits>

namespace kcgmm {

inline constexpr double kMinOutlierWeight = 1e-4;
inline constexpr double kMaxOutlierWeight = 0.5;

struct OutlierComponent {
  double weight = 0;  // w; 0: no outlier component
  double volume = 1;  // V (m³), the occupied box
  bool on() const { return weight > 0; }
  // ln(w / V), the outlier's term in every point's log-sum-exp (−∞ when off).
  double log_density() const {
    return on() ? std::log(weight) - std::log(volume) : -std::numeric_limits<double>::infinity();
  }
  // ln(1 − w), added to every real component's ln π_i.
  double log_inlier_weight() const { return on() ? std::log1p(-weight) : 0.0; }
};

// V: the box spanned by the points, each side grown by one voxel (the voxels'
// extent, not their centres) and at least 1 cm, so that a flat or single-point
// frame still has a finite density.
double occupied_box_volume(const PointSet& points);

// w's M-step update from the outlier's responsibility sum N_0 over N points.
double update_outlier_weight(double outlier_N, double N);

}  // namespace kcgmm
