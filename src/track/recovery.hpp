// Private to src/track: recovery of a frame gone bad (TrackOptions::recovery)
// and the limb search (TrackOptions::limb_search), one search mechanism.
//
// Recovery's trigger, needs_recovery(): the frame's penalised log-likelihood
// per point has dropped more than `drop_per_point` below the median of the last
// `window` accepted frames (a limb or the whole body has left the voxels it
// explained); or search_due(): the first fitted frame (check_first: a wrong
// start is caught at once), `check_every` frames since the last search, or
// (lost_every) a flagged frame that many after it. Its plan (recovery_plan):
// the look-alikes of the last good pose and of the current estimate — turned
// 180° about the vertical (front/back), limbs swapped left/right, both — and
// the current estimate turned by `turns_deg`. The limb search's trigger
// (limbs_due): a twistable limb whose hinged segment lacks support, `every`
// frames after the last search; its plan (limb_plan): those limbs twisted by
// `twists_deg` (body_hypotheses.hpp). The search, recover(): each start fitted
// on the frame with the tracking's options, screened first with at most 20 EM
// steps (8 for a re-aimed limb, which starts beside its voxels: 15–25 % faster
// tracking, the same figures but +0.09 cm on the run and +0.14 on CMU 01_01
// without --init); the starts that beat the current estimate on the frame by the plan's
// margin (nats per point) are fitted to convergence; the best few and the
// current estimate are tracked over the next frames (a mirror image can fit
// one frame better) and the best summed objective wins if it beats the current
// estimate's by the margin over all those points.
#pragma once

#include <kcgmm/core/track.hpp>

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm::detail {

class RecoveryMonitor {
 public:
  explicit RecoveryMonitor(const RecoveryOptions& options) : options_(options) {}
  // Whether the frame just fitted (objective per point) has gone bad: the drop.
  bool needs_recovery(double objective_per_point) const;
  // Whether a scheduled search is due: the first frame (check_first), every
  // check_every frames, or every lost_every frames while the lost rule flags
  // (`lost`: this frame is flagged).
  bool search_due(bool lost) const;
  // Whether a limb search may run (LimbSearchOptions::every since the last search).
  bool limb_search_due(int every) const;
  // Whether limb `joint` had its support on the last accepted frame (true
  // before the first): a limb unsupported now has just lost it.
  bool was_supported(int joint) const;
  // Records an accepted frame (after any recovery), and the limbs
  // (unsupported_limbs) that lack support in it as accepted.
  void accept(double objective_per_point, bool searched, std::vector<int> unsupported = {});
  // No frame accepted yet: a search now is the first frame's (check_first).
  bool first_frame() const { return accepted_ == 0; }

 private:
  const RecoveryOptions& options_;
  std::deque<double> recent_;
  int since_search_ = 0;
  std::size_t accepted_ = 0;
  std::vector<int> unsupported_;
};

struct Recovered {
  Pose pose;
  EmReport report;
  std::string from;  // which look-alike won, e.g. "last good pose turned 180 deg"
};

// A limb to re-aim: joint `joint` (a twistable one: shoulder, hip) and the point
// its limb should reach (the unexplained cluster's point farthest from it).
struct LimbAim {
  int joint = -1;
  Vec3 target = Vec3::Zero();
};

// What one search tries and how much better a start must be.
struct SearchPlan {
  bool look_alikes = false;        // the 180° / mirrored look-alikes and the last good pose
  std::vector<double> turns_deg;   // the current estimate turned about the vertical
  std::vector<int> twist_joints;   // limbs twisted (body_hypotheses.hpp) ...
  std::vector<double> twists_deg;  // ... by each of these angles
  std::vector<LimbAim> aims;       // limbs re-aimed from their joint and from their hinge (aimed_limb)
  std::vector<int> into_range;     // joints brought back into their range (joint_into_range)
  double min_gain_per_point = 0;   // nats per point, on the frame and over the look-ahead
  // With `agrees` given to recover(): the lower margin of the starts the
  // images must confirm (LimbSearchOptions::min_gain_with_images).
  double min_gain_confirmed = 0;
  bool empty() const {
    return !look_alikes && turns_deg.empty() && twist_joints.empty() && aims.empty() && into_range.empty();
  }
};
// The recovery's search (RecoveryOptions), and a limb search of `limbs`.
SearchPlan recovery_plan(const TrackOptions& options);
SearchPlan limb_plan(const TrackOptions& options, const std::vector<int>& limbs);

// The connected clusters (links of `link` m) of the points no component
// explains (Mahalanobis distance above kExplainedMahalanobis from every one),
// largest first.
std::vector<std::vector<Vec3>> unexplained_clusters(const Model& model, const PointSet& points, const Pose& pose,
                                                    double link);
// The limbs a cluster may belong to: of the twistable joints whose limb can
// reach the cluster's centroid, the two nearest to it, when the cluster holds at
// least `share` of the points expected of that limb's hinged segment and what
// hangs below it; each joint once (its largest cluster).
std::vector<LimbAim> unexplained_limbs(const Model& model, const Pose& pose,
                                       const std::vector<std::vector<Vec3>>& clusters,
                                       const std::vector<SegmentSupport>& support, double share);
// The limb search a frame runs now (LimbSearchOptions, the monitor's spacing):
// the limbs lacking support (limbs_due) twisted, and the limbs whose voxels are
// left unexplained (unexplained_limbs) twisted and re-aimed, and the joint
// bent beyond its range by more than the lost rule allows (`limit`, the
// frame's worst: quality.hpp) brought back into it; empty when none.
SearchPlan limb_search_plan(const Model& model, const TrackOptions& options, const RecoveryMonitor& monitor,
                            const PointSet& points, const Pose& pose, const std::vector<SegmentSupport>& support,
                            const LimitExcess& limit = {});

// The best of the plan's starts and the current estimate: the starts that beat
// it on the frame by the margin, the best `contenders` of them, are tracked
// with it over `lookahead` (the next frames) and the largest summed objective
// wins when it beats the current estimate's by the margin there too; nullopt
// when the current estimate stays.
// With `agrees` (whether the frame's images agree better with a pose than with
// the current estimate), a start that beats it by only the plan's
// min_gain_confirmed is kept when `agrees` says so; its `from` says
// "confirmed by the silhouettes".
std::optional<Recovered> recover(const Model& model, const PointSet& points, const Pose& last_good, const Pose& current,
                                 const EmReport& current_report, const EmOptions& options,
                                 const std::vector<PointSet>& lookahead, const SearchPlan& plan,
                                 std::size_t contenders = 3, const std::function<bool(const Pose&)>& agrees = {});

// The twistable joints (body_hypotheses.hpp) whose hinged segment holds fewer
// than `share` of its expected points, among segments expected to hold at
// least `min_expected`.
std::vector<int> unsupported_limbs(const Model& model, const std::vector<SegmentSupport>& support, double share,
                                   double min_expected);
// The same with the limb search's share (LimbSearchOptions::min_support) and
// the lost rule's min_expected_points; empty with the search off.
std::vector<int> unsupported_limbs(const Model& model, const TrackOptions& options,
                                   const std::vector<SegmentSupport>& support);
// The limbs a frame with this support searches now (LimbSearchOptions): every
// unsupported limb when the monitor's spacing allows a search, else
// (LimbSearchOptions::at_loss) those that had their support on the last
// accepted frame; empty when none or the search is off.
std::vector<int> limbs_due(const Model& model, const TrackOptions& options, const RecoveryMonitor& monitor,
                           const std::vector<SegmentSupport>& support);

}  // namespace kcgmm::detail
