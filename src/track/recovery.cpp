// Recovery of a frame gone bad (recovery.hpp).
#include "track/recovery.hpp"

#include "track/body_hypotheses.hpp"

#include <algorithm>
#include <vector>

namespace kcgmm::detail {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

bool RecoveryMonitor::search_due() const {
  if (options_.check_first && accepted_ == 0) return true;
  return options_.check_every > 0 && since_search_ + 1 >= options_.check_every;
}

bool RecoveryMonitor::needs_recovery(double objective_per_point) const {
  if (recent_.size() < 3) return false;
  std::vector<double> v(recent_.begin(), recent_.end());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return objective_per_point < v[v.size() / 2] - options_.drop_per_point;
}

void RecoveryMonitor::accept(double objective_per_point, bool searched) {
  since_search_ = searched ? 0 : since_search_ + 1;
  ++accepted_;
  recent_.push_back(objective_per_point);
  while (recent_.size() > static_cast<std::size_t>(std::max(1, options_.window))) recent_.pop_front();
}

std::optional<Recovered> recover(const Model& model, const PointSet& points, const Pose& last_good, const Pose& current,
                                 const EmReport& current_report, const EmOptions& options,
                                 const std::vector<PointSet>& lookahead, std::size_t contenders) {
  struct Start {
    std::string from;
    Pose pose;
  };
  std::vector<Start> starts = {{"last good pose", last_good}};
  if (model.segment_index("torso") == model.root) {  // a body: its look-alikes
    const std::pair<std::string, const Pose*> bases[] = {{"last good pose", &last_good},
                                                         {"current estimate", &current}};
    for (const auto& [name, base] : bases) {
      const Pose turned = turned_about_vertical(*base, model.root, kPi);
      starts.push_back({name + " turned 180 deg", turned});
      starts.push_back({name + ", limbs swapped", swapped_limbs(model, *base)});
      starts.push_back({name + " turned 180 deg, limbs swapped", swapped_limbs(model, turned)});
    }
  }
  // Every start refitted on the frame; the current estimate competes as it is.
  std::vector<Recovered> fitted;
  fitted.push_back(Recovered{current, current_report, ""});
  for (Start& st : starts) {
    EmReport r = fit(model, points, st.pose, options);
    fitted.push_back(Recovered{std::move(st.pose), std::move(r), std::move(st.from)});
  }
  std::stable_sort(fitted.begin(), fitted.end(),
                   [](const Recovered& a, const Recovered& b) { return a.report.objective > b.report.objective; });
  // One frame can prefer a mirror image; the next frames' motion settles it: the
  // best `contenders` are tracked over them and ranked by the summed objective.
  const std::size_t n = std::min(fitted.size(), lookahead.empty() ? std::size_t(1) : contenders);
  std::size_t winner = 0;
  double best_total = -1e300;
  for (std::size_t k = 0; k < n; ++k) {
    double total = fitted[k].report.objective;
    Pose p = fitted[k].pose;
    for (const PointSet& next : lookahead) total += fit(model, next, p, options).objective;
    if (total > best_total) {
      best_total = total;
      winner = k;
    }
  }
  if (fitted[winner].from.empty()) return std::nullopt;  // the current estimate stays
  return std::move(fitted[winner]);
}

}  // namespace kcgmm::detail
