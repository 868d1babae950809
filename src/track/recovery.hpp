// Private to src/track: recovery of a frame gone bad (TrackOptions::recovery).
//
// The trigger, needs_recovery(): the frame's penalised log-likelihood per point
// has dropped more than `drop_per_point` below the median of the last `window`
// accepted frames (a limb or the whole body has left the voxels it explained);
// or it is the first fitted frame (check_first: a wrong start is caught at
// once), or `check_every` frames have passed since the last search. The search,
// recover(): EM from the look-alikes of the last good pose and of the current
// estimate — turned 180° about the vertical (front/back), limbs swapped
// left/right, both — each on the frame with the tracking's options; the best
// few, with the current estimate, are tracked over the next frames (a mirror
// image can fit one frame better) and the best summed objective wins.
#pragma once

#include <kcgmm/core/track.hpp>

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm::detail {

class RecoveryMonitor {
 public:
  explicit RecoveryMonitor(const RecoveryOptions& options) : options_(options) {}
  // Whether the frame just fitted (objective per point) has gone bad: the drop.
  bool needs_recovery(double objective_per_point) const;
  // Whether a periodic search is due (check_every).
  bool search_due() const;
  // Records an accepted frame (after any recovery).
  void accept(double objective_per_point, bool searched);

 private:
  const RecoveryOptions& options_;
  std::deque<double> recent_;
  int since_search_ = 0;
  std::size_t accepted_ = 0;
};

struct Recovered {
  Pose pose;
  EmReport report;
  std::string from;  // which look-alike won, e.g. "last good pose turned 180 deg"
};

// The best of the look-alikes and the current estimate: the `contenders` with
// the best objectives on the frame are each tracked over `lookahead` (the next
// frames) and the largest summed objective wins; nullopt when that is the
// current estimate.
std::optional<Recovered> recover(const Model& model, const PointSet& points, const Pose& last_good, const Pose& current,
                                 const EmReport& current_report, const EmOptions& options,
                                 const std::vector<PointSet>& lookahead, std::size_t contenders = 3);

}  // namespace kcgmm::detail
