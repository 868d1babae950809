// Recovery of a frame gone bad (recovery.hpp).
#include "track/recovery.hpp"

#include "track/body_hypotheses.hpp"
#include "track/tracked_objective.hpp"

#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/quality.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <unordered_map>
#include <vector>

namespace kcgmm::detail {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr int kScreenIterations = 20;
constexpr int kAimScreenIterations = 8;  // a re-aimed limb starts near its voxels
}  // namespace

bool RecoveryMonitor::search_due(bool lost) const {
  if (options_.check_first && accepted_ == 0) return true;
  if (options_.check_every > 0 && since_search_ + 1 >= options_.check_every) return true;
  return lost && options_.lost_every > 0 && since_search_ + 1 >= options_.lost_every;
}

bool RecoveryMonitor::limb_search_due(int every) const { return since_search_ + 1 >= every; }

bool RecoveryMonitor::was_supported(int joint) const {
  return std::find(unsupported_.begin(), unsupported_.end(), joint) == unsupported_.end();
}

std::vector<int> unsupported_limbs(const Model& model, const std::vector<SegmentSupport>& support, double share,
                                   double min_expected) {
  std::vector<int> out;
  for (int j : twistable_joints(model))
    for (int i : hinged_below(model, j))
      if (static_cast<std::size_t>(i) < support.size() && support[i].expected >= min_expected &&
          support[i].points < share * support[i].expected) {
        out.push_back(j);
        break;
      }
  return out;
}

std::vector<int> limbs_due(const Model& model, const TrackOptions& options, const RecoveryMonitor& monitor,
                           const std::vector<SegmentSupport>& support) {
  const LimbSearchOptions& o = options.limb_search;
  if (!o.enabled || o.twists_deg.empty() || !(o.min_support > 0)) return {};
  const bool due = monitor.limb_search_due(o.every);
  if (!due && !o.at_loss) return {};
  std::vector<int> limbs = unsupported_limbs(model, support, o.min_support, options.lost_rule.min_expected_points);
  if (!due) std::erase_if(limbs, [&](int j) { return !monitor.was_supported(j); });
  return limbs;
}

std::vector<int> unsupported_limbs(const Model& model, const TrackOptions& options,
                                   const std::vector<SegmentSupport>& support) {
  const LimbSearchOptions& o = options.limb_search;
  if (!o.enabled || !(o.min_support > 0)) return {};
  return unsupported_limbs(model, support, o.min_support, options.lost_rule.min_expected_points);
}

std::vector<std::vector<Vec3>> unexplained_clusters(const Model& model, const PointSet& points, const Pose& pose,
                                                    double link) {
  std::vector<Vec3> un;
  for (std::size_t n : unexplained_points(model, points, pose)) un.emplace_back(points.x[n], points.y[n], points.z[n]);
  // Union-find over the points within `link` of each other, found through a
  // grid of cells `link` wide (a point's neighbours lie in the 27 cells around it).
  const auto cell = [&](const Vec3& y) {
    return std::array<long long, 3>{static_cast<long long>(std::floor(y.x() / link)),
                                    static_cast<long long>(std::floor(y.y() / link)),
                                    static_cast<long long>(std::floor(y.z() / link))};
  };
  const auto key = [](const std::array<long long, 3>& c) {
    return ((c[0] & 0x1fffff) << 42) | ((c[1] & 0x1fffff) << 21) | (c[2] & 0x1fffff);
  };
  std::unordered_map<long long, std::vector<int>> cells;
  for (int n = 0; n < static_cast<int>(un.size()); ++n) cells[key(cell(un[n]))].push_back(n);
  std::vector<int> parent(un.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (int n = 0; n < static_cast<int>(un.size()); ++n) {
    const auto c = cell(un[n]);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == cells.end()) continue;
          for (int m : it->second)
            if (m < n && (un[m] - un[n]).squaredNorm() <= link * link) parent[find(m)] = find(n);
        }
  }
  std::unordered_map<int, std::vector<Vec3>> by_root;
  for (int n = 0; n < static_cast<int>(un.size()); ++n) by_root[find(n)].push_back(un[n]);
  std::vector<std::vector<Vec3>> out;
  for (auto& [root, cluster] : by_root) out.push_back(std::move(cluster));
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

std::vector<LimbAim> unexplained_limbs(const Model& model, const Pose& pose,
                                       const std::vector<std::vector<Vec3>>& clusters,
                                       const std::vector<SegmentSupport>& support, double share) {
  struct Limb {
    int joint;
    Vec3 at;
    double reach = 0, expected = 0;
  };
  std::vector<Limb> limbs;
  for (int j : twistable_joints(model)) {
    Limb L{j, joint_position(model, pose, j)};
    for (int i : segments_below(model, j)) {
      const Vec3& h = model.segments[i].shape.half_extents;
      L.reach = std::max(L.reach, (pose.components[i].mu - L.at).norm() + h.maxCoeff());
      if (i != model.joints[j].tail && static_cast<std::size_t>(i) < support.size()) L.expected += support[i].expected;
    }
    if (L.expected > 0) limbs.push_back(L);
  }
  std::vector<LimbAim> out;
  for (const std::vector<Vec3>& cluster : clusters) {
    Vec3 centroid = Vec3::Zero();
    for (const Vec3& y : cluster) centroid += y;
    centroid /= static_cast<double>(cluster.size());
    std::vector<const Limb*> near;
    for (const Limb& L : limbs)
      if ((centroid - L.at).norm() <= L.reach && static_cast<double>(cluster.size()) >= share * L.expected)
        near.push_back(&L);
    std::sort(near.begin(), near.end(),
              [&](const Limb* a, const Limb* b) { return (centroid - a->at).norm() < (centroid - b->at).norm(); });
    if (near.size() > 2) near.resize(2);
    for (const Limb* L : near) {
      if (std::any_of(out.begin(), out.end(), [&](const LimbAim& a) { return a.joint == L->joint; })) continue;
      Vec3 far = centroid;
      for (const Vec3& y : cluster)
        if ((y - L->at).norm() > (far - L->at).norm()) far = y;
      out.push_back({L->joint, far});
    }
  }
  return out;
}

SearchPlan limb_search_plan(const Model& model, const TrackOptions& options, const RecoveryMonitor& monitor,
                            const PointSet& points, const Pose& pose, const std::vector<SegmentSupport>& support,
                            const LimitExcess& limit) {
  const LimbSearchOptions& o = options.limb_search;
  if (!o.enabled) return {};
  // A hinge (an elbow, a knee) bent beyond its range by more than the lost
  // rule allows (the frame's worst excess) is brought back into it on that
  // frame, due or not: a shin folded the wrong way. Spherical joints are left
  // to the twists and aims (the pelvis twisting past its range with the hips
  // in a turn is not a fold: searched on every such frame of CMU 01_01, 463 of
  // 1376, no start was kept).
  SearchPlan plan = limb_plan(options, {});
  const double max_limit = options.lost_rule.max_limit_displacement;
  if (max_limit > 0 && limit.joint >= 0 && limit.displacement > max_limit &&
      model.joints[limit.joint].type != JointType::spherical)
    plan.into_range.push_back(limit.joint);
  plan.twist_joints = limbs_due(model, options, monitor, support);
  if (!monitor.limb_search_due(o.every)) return plan;
  if (o.min_unexplained > 0 && !points.empty()) {
    // Links one voxel diagonal apart (a face or an edge neighbour); points
    // without a grid: the model's smallest half extent.
    double link = std::sqrt(2.0) * points.voxel_size * 1.01;
    if (!(link > 0)) {
      link = std::numeric_limits<double>::infinity();
      for (const Segment& seg : model.segments) link = std::min(link, seg.shape.half_extents.minCoeff());
    }
    plan.aims =
        unexplained_limbs(model, pose, unexplained_clusters(model, points, pose, link), support, o.min_unexplained);
  }
  return plan;
}

SearchPlan recovery_plan(const TrackOptions& options) {
  SearchPlan plan;
  plan.look_alikes = options.recovery.look_alikes;
  plan.turns_deg = options.recovery.turns_deg;
  plan.min_gain_per_point = options.recovery.min_gain_per_point;
  return plan;
}

SearchPlan limb_plan(const TrackOptions& options, const std::vector<int>& limbs) {
  SearchPlan plan;
  plan.twist_joints = limbs;
  plan.twists_deg = options.limb_search.twists_deg;
  plan.min_gain_per_point = options.limb_search.min_gain_per_point;
  plan.min_gain_confirmed = options.limb_search.min_gain_with_images;
  return plan;
}

bool RecoveryMonitor::needs_recovery(double objective_per_point) const {
  if (recent_.size() < 3) return false;
  std::vector<double> v(recent_.begin(), recent_.end());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return objective_per_point < v[v.size() / 2] - options_.drop_per_point;
}

void RecoveryMonitor::accept(double objective_per_point, bool searched, std::vector<int> unsupported) {
  since_search_ = searched ? 0 : since_search_ + 1;
  unsupported_ = std::move(unsupported);
  ++accepted_;
  recent_.push_back(objective_per_point);
  while (recent_.size() > static_cast<std::size_t>(std::max(1, options_.window))) recent_.pop_front();
}

std::optional<Recovered> recover(const Model& model, const PointSet& points, const Pose& last_good, const Pose& current,
                                 const EmReport& current_report, const EmOptions& options,
                                 const std::vector<PointSet>& lookahead, const SearchPlan& plan, std::size_t contenders,
                                 const std::function<bool(const Pose&)>& agrees) {
  struct Start {
    std::string from;
    Pose pose;
    int screen = kScreenIterations;
  };
  const auto degrees = [](double t) { return std::to_string(static_cast<int>(std::lround(t))) + " deg"; };
  std::vector<Start> starts;
  if (plan.look_alikes) starts.push_back({"last good pose", last_good});
  for (double t : plan.turns_deg)
    starts.push_back(
        {"current estimate turned " + degrees(t), turned_about_vertical(current, model.root, t * kPi / 180)});
  for (int j : plan.twist_joints)
    for (double t : plan.twists_deg)
      starts.push_back({"current estimate, " + model.joints[j].name + " twisted " + degrees(t),
                        twisted_limb(model, current, j, t * kPi / 180)});
  // A hinge folded within its range (a shin up behind the thigh) keeps its fold
  // through every twist of the limb: it is also started straight.
  for (int j : plan.twist_joints)
    for (int h : hinges_below(model, j))
      starts.push_back({"current estimate, " + model.joints[h].name + " straightened",
                        hinge_straightened(model, current, h), kAimScreenIterations});
  for (const LimbAim& a : plan.aims) {  // from the limb's joint, then from its hinge
    starts.push_back({"current estimate, " + model.joints[a.joint].name + " aimed at unexplained voxels",
                      aimed_limb(model, current, a.joint, a.target), kAimScreenIterations});
    for (int h : hinges_below(model, a.joint))
      starts.push_back({"current estimate, " + model.joints[h].name + " aimed at unexplained voxels",
                        aimed_limb(model, current, h, a.target), kAimScreenIterations});
  }
  for (int j : plan.into_range)
    starts.push_back({"current estimate, " + model.joints[j].name + " brought into its range",
                      joint_into_range(model, current, j), kAimScreenIterations});
  if (plan.look_alikes && model.segment_index("torso") == model.root) {  // a body: its look-alikes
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
  // Screened first with at most kScreenIterations EM steps (kAimScreenIterations
  // for a re-aimed limb; a start far from the data would take the full
  // budget): only the starts that already beat the
  // current estimate by the margin are fitted on to convergence.
  EmOptions screen = options;  // max_iterations: each start's screen
  // On this frame: the voxels' margin, or with the images the lower one (the
  // starts between the two are kept only if the images agree, below).
  const double gain = agrees ? std::min(plan.min_gain_confirmed, plan.min_gain_per_point) : plan.min_gain_per_point;
  const double margin = gain * static_cast<double>(points.size());
  for (Start& st : starts) {
    screen.max_iterations = std::min(options.max_iterations, st.screen);
    EmReport r = fit(model, points, st.pose, screen);
    if (r.objective > current_report.objective + margin && options.max_iterations > screen.max_iterations) {
      const int screened = r.iterations;
      r = fit(model, points, st.pose, options);
      r.iterations += screened;
    }
    fitted.push_back(Recovered{std::move(st.pose), std::move(r), std::move(st.from)});
  }
  std::stable_sort(fitted.begin(), fitted.end(),
                   [](const Recovered& a, const Recovered& b) { return a.report.objective > b.report.objective; });
  // One frame can prefer a mirror image; the next frames' motion settles it: the
  // best `contenders` of the starts that beat the current estimate on this frame
  // by the margin, and the current estimate always, are tracked over them and
  // ranked by the summed objective; a start must beat the current estimate by
  // min_gain_per_point over every point of those frames. (A start that loses
  // this frame is not tracked: the look-ahead rejects one-frame winners, it does
  // not promote losers, and it is the cost.) With the images, a start past only
  // the lower margin on this frame competes when they agree better with it.
  const double high = plan.min_gain_per_point * static_cast<double>(points.size());
  const std::size_t limit = lookahead.empty() ? std::size_t(1) : contenders;
  std::vector<std::size_t> admitted;                  // into fitted, best first
  std::vector<bool> confirmed(fitted.size(), false);  // by the images
  for (std::size_t k = 0; k < fitted.size() && admitted.size() < limit; ++k) {
    const Recovered& f = fitted[k];
    if (f.from.empty() || !(f.report.objective > current_report.objective + margin)) break;  // sorted
    if (agrees && !(f.report.objective > current_report.objective + high)) {
      if (!agrees(f.pose)) continue;
      confirmed[k] = true;
    }
    admitted.push_back(k);
  }
  if (admitted.empty()) return std::nullopt;
  double points_total = static_cast<double>(points.size());
  for (const PointSet& next : lookahead) points_total += static_cast<double>(next.size());
  const auto current_index = static_cast<std::size_t>(
      std::find_if(fitted.begin(), fitted.end(), [](const Recovered& f) { return f.from.empty(); }) - fitted.begin());
  admitted.push_back(current_index);
  std::size_t winner = current_index;
  double best_total = -1e300, current_total = -1e300;
  for (std::size_t k : admitted) {  // in rank order, the current estimate last
    const double total = fitted[k].report.objective + tracked_objective(model, lookahead, fitted[k].pose, options);
    if (k == current_index) current_total = total;
    if (total > best_total) {
      best_total = total;
      winner = k;
    }
  }
  if (best_total < current_total + gain * points_total) return std::nullopt;
  if (winner == current_index) return std::nullopt;  // the current estimate stays
  if (best_total < current_total + plan.min_gain_per_point * points_total ||
      !(fitted[winner].report.objective > current_report.objective + high)) {
    // Past the lower margin only: the images decide.
    if (!agrees || (!confirmed[winner] && !agrees(fitted[winner].pose))) return std::nullopt;
    fitted[winner].from += " (confirmed by the silhouettes)";
  }
  return std::move(fitted[winner]);
}

}  // namespace kcgmm::detail
