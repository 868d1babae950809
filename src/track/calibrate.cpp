// Segment lengths from one frame's joints (initialize.hpp, calibrate_lengths).
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/initialize.hpp>

#include <algorithm>
#include <cmath>

namespace kcgmm {

namespace {

struct NamedPoint {
  std::string name;
  Vec3 local;
};

}  // namespace

bool needs_joint_fit(const Model& model, const PoseRecord& record) {
  bool all_segments = !record.segments.empty();
  for (const auto& s : model.segments) all_segments = all_segments && record.segments.count(s.name) > 0;
  return !all_segments && !record.joints.empty();
}

Model calibrate_lengths(const Model& model, const std::map<std::string, Vec3>& targets,
                        const CalibrationOptions& options, CalibrationReport* report) {
  if (!(options.min_scale > 0) || !(options.max_scale >= options.min_scale))
    throw OptionError("calibration: need 0 < min_scale <= max_scale");
  Model out = model;
  CalibrationReport r;
  r.scale.assign(model.segments.size(), 1.0);
  for (int i = 0; i < model.num_segments(); ++i) {
    std::vector<NamedPoint> points;
    for (const Joint& J : model.joints) {
      if (J.head == i) points.push_back({J.name, J.a_head});
      if (J.tail == i) points.push_back({J.name, J.a_tail});
    }
    for (const Site& s : model.sites)
      if (s.segment == i) points.push_back({s.name, s.offset});
    const int ax = model.segments[i].shape.long_axis();
    // The pair of target-matched points farthest apart along the long axis.
    double best = 0;
    const NamedPoint *p = nullptr, *q = nullptr;
    for (std::size_t a = 0; a < points.size(); ++a)
      for (std::size_t b = a + 1; b < points.size(); ++b) {
        if (!targets.count(points[a].name) || !targets.count(points[b].name)) continue;
        const double sep = std::abs(points[a].local[ax] - points[b].local[ax]);
        if (sep > best) {
          best = sep;
          p = &points[a];
          q = &points[b];
        }
      }
    if (!p || best < options.min_separation) continue;
    const double model_length = (p->local - q->local).norm();
    const double target_length = (targets.at(p->name) - targets.at(q->name)).norm();
    const double s = std::clamp(target_length / model_length, options.min_scale, options.max_scale);
    r.scale[i] = s;
    r.pairs.push_back(model.segments[i].name + ": " + p->name + "-" + q->name);
    Segment& seg = out.segments[i];
    seg.shape.half_extents[ax] *= s;
    seg.lambda = seg.shape.second_moments();
    for (Joint& J : out.joints) {
      if (J.head == i) J.a_head[ax] *= s;
      if (J.tail == i) J.a_tail[ax] *= s;
    }
    for (Site& site : out.sites)
      if (site.segment == i) site.offset[ax] *= s;
  }
  out.compute_rest_centers(model.rest_centers[model.root]);
  out.validate();
  if (report) *report = r;
  return out;
}

}  // namespace kcgmm
