// The report's per-frame numbers (report_data.hpp).
#include "report/report_data.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/rotation.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace kcgmm::report {
namespace {

constexpr float kMissing = std::numeric_limits<float>::quiet_NaN();
constexpr double kDegreesPerRadian = 180.0 / M_PI;

float mean_or_missing(double sum, std::size_t n) { return n ? static_cast<float>(sum / double(n)) : kMissing; }

}  // namespace

Histogram mode_histogram(const std::vector<double>& values) {
  if (values.empty()) throw Error("mode_histogram: empty sample");
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  Histogram h;
  h.min = *lo;
  const double range = *hi - *lo;
  if (range == 0) {
    h.width = 0;
    h.counts = {values.size()};
    return h;
  }
  // eval.hpp: Freedman–Diaconis width clamped to [range/200, range/10].
  const double iqr = percentile(values, 75) - percentile(values, 25);
  const double fd = 2 * iqr * std::pow(double(values.size()), -1.0 / 3.0);
  h.width = std::clamp(fd, range / 200, range / 10);
  const std::size_t bins = static_cast<std::size_t>(std::ceil(range / h.width));
  h.counts.assign(bins, 0);
  for (const double v : values) {
    std::size_t k = static_cast<std::size_t>(std::floor((v - h.min) / h.width));
    h.counts[std::min(k, bins - 1)] += 1;
  }
  return h;
}

std::vector<std::string> point_names(const Model& model) {
  std::vector<std::string> names;
  for (const Joint& j : model.joints) names.push_back(j.name);
  for (const Site& s : model.sites) names.push_back(s.name);
  return names;
}

std::vector<std::pair<int, int>> skeleton_edges(const Model& model) {
  const int num_joints = model.num_joints();
  const int num_points = num_joints + static_cast<int>(model.sites.size());
  const KinematicTree& tree = model.tree();
  std::vector<std::pair<int, int>> edges;
  for (int s = 0; s < model.num_segments(); ++s) {
    const int parent = tree.parent_joint[s];
    std::vector<int> attached = tree.child_joints[s];
    for (int k = 0; k < static_cast<int>(model.sites.size()); ++k)
      if (model.sites[k].segment == s) attached.push_back(num_joints + k);
    const int from = parent >= 0 ? parent : num_points + s;
    for (const int to : attached) edges.emplace_back(from, to);
  }
  return edges;
}

double rotation_angle_deg(const Mat3& a, const Mat3& b) {
  return kDegreesPerRadian * so3::geodesic_angle(so3::project(a), so3::project(b));
}

FrameErrors frame_errors(const Model& model, const std::vector<PoseRecord>& estimate,
                         const std::vector<const PoseRecord*>& truth_for, const EvalReport& evaluation) {
  const std::vector<std::string> points = point_names(model);
  const std::size_t frames = estimate.size(), num_points = points.size();
  FrameErrors out;
  out.joint_mean.assign(frames, kMissing);
  out.relative_mean.assign(frames, kMissing);
  out.center_mean.assign(frames, kMissing);
  out.angle_mean.assign(frames, kMissing);
  out.joint.assign(frames * num_points, kMissing);
  const std::set<long> evaluated(evaluation.frames.evaluated.begin(), evaluation.frames.evaluated.end());
  const std::string& reference = evaluation.relative_to;

  for (std::size_t f = 0; f < frames; ++f) {
    const PoseRecord& e = estimate[f];
    const PoseRecord* t = truth_for[f];
    if (!t || !evaluated.count(e.frame)) continue;
    for (std::size_t p = 0; p < num_points; ++p) {
      const auto te = t->joints.find(points[p]), ee = e.joints.find(points[p]);
      if (te != t->joints.end() && ee != e.joints.end())
        out.joint[f * num_points + p] = static_cast<float>((te->second - ee->second).norm());
    }
    double sum = 0, relative_sum = 0;
    std::size_t n = 0, relative_n = 0;
    const auto t_ref = reference.empty() ? t->joints.end() : t->joints.find(reference);
    const auto e_ref = reference.empty() ? e.joints.end() : e.joints.find(reference);
    const bool relative = t_ref != t->joints.end() && e_ref != e.joints.end();
    for (const auto& [name, truth_point] : t->joints) {
      const auto it = e.joints.find(name);
      if (it == e.joints.end()) continue;
      const double error = (truth_point - it->second).norm();
      out.joint_sample.push_back(error);
      sum += error;
      ++n;
      if (relative && name != reference) {
        const double r = ((truth_point - t_ref->second) - (it->second - e_ref->second)).norm();
        out.relative_sample.push_back(r);
        relative_sum += r;
        ++relative_n;
      }
    }
    out.joint_mean[f] = mean_or_missing(sum, n);
    out.relative_mean[f] = mean_or_missing(relative_sum, relative_n);
    double center_sum = 0, angle_sum = 0;
    std::size_t segments = 0;
    for (const auto& [name, truth_segment] : t->segments) {
      const auto it = e.segments.find(name);
      if (it == e.segments.end()) continue;
      const double c = (truth_segment.center - it->second.center).norm();
      const double a = rotation_angle_deg(truth_segment.rotation, it->second.rotation);
      out.center_sample.push_back(c);
      out.angle_sample.push_back(a);
      center_sum += c;
      angle_sum += a;
      ++segments;
    }
    out.center_mean[f] = mean_or_missing(center_sum, segments);
    out.angle_mean[f] = mean_or_missing(angle_sum, segments);
  }
  return out;
}

}  // namespace kcgmm::report
