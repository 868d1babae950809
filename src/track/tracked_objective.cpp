// A start judged by the frames after it (tracked_objective.hpp).
#include "track/tracked_objective.hpp"

namespace kcgmm::detail {

double tracked_objective(const Model& model, const std::vector<PointSet>& frames, Pose start,
                         const EmOptions& options) {
  double total = 0;
  for (const PointSet& f : frames) total += fit(model, f, start, options).objective;
  return total;
}

}  // namespace kcgmm::detail
