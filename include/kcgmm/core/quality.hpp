// Fit quality of one frame, without truth (beyond the paper).
//
// After EM, one pass over the points measures how well the fitted mixture
// explains them, and a documented rule turns that into a "lost" judgement:
//  * explained: the share of points within Mahalanobis distance
//    kExplainedMahalanobis (3) of some component, d² = (y − μ_i)ᵀ Σ_i⁻¹ (y − μ_i).
//    A solid ellipsoid's surface lies at d = √5 ≈ 2.24 of its own Gaussian
//    (Λ = half-extents²/5), so a correct fit explains nearly every voxel of a
//    clean hull; voxels no segment covers (a limb left behind, clutter) are not
//    explained.
//  * log_likelihood_per_point: the data log-likelihood of the fit over N (the
//    whole mixture's, outlier included when on).
//  * outlier_share: Σ_n α_{n,0} / N when the outlier component is on.
//  * per-segment support: the points whose most likely component is that
//    segment (the outlier's points count for no segment), against the count its
//    volume predicts: volume / voxel_size³ for a voxel grid, otherwise
//    N · volume / total volume.
//  * limit: the joint degree of freedom furthest beyond its range of motion
//    (Joint::range; joints without one are not judged), as an angle and as the
//    displacement it makes at the tail segment's far end: the angle times the
//    distance from the joint to that end (the tail anchor's length plus the
//    largest half extent: a limb's length, as it hangs from its end; less for
//    the pelvis, which hangs from near its centre) for flexion and abduction,
//    times its width (the middle half extent) for a spherical joint's twist. A
//    knee bent forwards by 30° moves a 38 cm shin's end 20 cm; a wrist the same
//    angle moves an 8.5 cm hand 4.5 cm.
//  * lost (LostRule): explained < min_explained, or a joint's limit displacement
//    > max_limit_displacement, or some segment whose expected count is at least
//    min_expected_points has support < min_support · expected.
// An empty frame is lost. Cost: O(N K), about one E-step.
//
// The default thresholds were frozen by scripts/lost-rule.py on the tune clips'
// runs (docs/measurements.md, "the lost rule": the Bandai run and walk, each from the
// frame-0 joints, turned 180° and with the arms swapped), by the best Youden
// index (true-positive rate − false-positive rate, which does not reward
// flagging everything when most tuning frames are lost). Occupancy alone
// cannot see a body turned 180° (it fits a symmetric hull about as well) and
// 4-camera hulls leave 10–20 % of the voxels unexplained in well-tracked frames
// (CMU 01_01: median 0.86), so explained only catches a collapse; a limb bent
// beyond its range is what a wrong pose shows. Support stays off (min_support 0;
// 2 cm hulls leave the hands with no voxels of their own in good frames).
// Precision and recall on clips not used to tune it are in docs/measurements.md.
#pragma once

#include <kcgmm/core/fit.hpp>
#include <kcgmm/core/poses.hpp>

#include <string>
#include <vector>

namespace kcgmm {

struct LostRule {
  double min_explained = 0.75;
  double max_limit_displacement = 0.08;  // m beyond the range of motion (0: not judged)
  double min_support = 0;                // support / expected, per segment (0: not judged)
  double min_expected_points = 10;       // segments expected to hold fewer are not judged
  // Empty when valid, else the reason (names the field).
  std::string validate() const;
};

// kExplainedMahalanobis and SegmentSupport: poses.hpp (the poses format stores them).

// The joint degree of freedom furthest beyond its range (see above).
struct LimitExcess {
  int joint = -1;           // -1: every judged angle within its range
  int dof = 0;              // index into joint_angles()' values of that joint
  double angle = 0;         // radians beyond the range
  double displacement = 0;  // m, at the tail segment's far end
};

// The worst limit excess of `pose` (joint_angles() against Joint::range).
LimitExcess limit_excess(const Model& model, const Pose& pose);

struct FitQuality {
  double explained = 0;
  double log_likelihood_per_point = 0;
  bool has_outlier = false;
  double outlier_share = 0;             // meaningful when has_outlier
  std::vector<SegmentSupport> support;  // index-aligned with Model::segments
  LimitExcess limit;
  bool lost = false;
  std::string lost_reason;  // empty unless lost: which criterion failed
};

// The quality of `pose` as the fit of `points`; `report` is the EM report of
// that fit (log-likelihood, outlier weight and volume). Throws OptionError for
// an invalid rule.
FitQuality fit_quality(const Model& model, const PointSet& points, const Pose& pose, const EmReport& report,
                       const LostRule& rule = {});

// The indices of the points no component explains (farther than
// kExplainedMahalanobis from every one): the complement of `explained`.
std::vector<std::size_t> unexplained_points(const Model& model, const PointSet& points, const Pose& pose);

// Applies `rule` to already measured quality (sets lost and lost_reason).
void judge_lost(const Model& model, FitQuality& quality, const LostRule& rule);

}  // namespace kcgmm
