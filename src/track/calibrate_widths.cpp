// Segment widths from the hull (calibrate_widths.hpp).
#include "fit/e_step.hpp"

#include <kcgmm/core/calibrate_widths.hpp>
#include <kcgmm/core/error.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

namespace kcgmm {

namespace {

// The measuring run's frames, each read once: what track() reads of
// [first, end) is kept until the E-step of its fitted pose takes it (at most
// the frames between the one fitted and track()'s look-ahead).
class KeptFrames : public FrameSource {
 public:
  KeptFrames(const FrameSource& frames, std::size_t first, std::size_t end)
      : frames_(frames), first_(first), end_(end) {}
  std::size_t size() const override { return frames_.size(); }
  std::string name(std::size_t index) const override { return frames_.name(index); }
  PointSet load(std::size_t index) const override {
    PointSet points = frames_.load(index);
    if (index >= first_ && index < end_) kept_[index] = points;
    return points;
  }
  // Frame `index` as track() read it (or read now), no longer kept.
  PointSet take(std::size_t index) const {
    const auto it = kept_.find(index);
    if (it == kept_.end()) return frames_.load(index);
    PointSet points = std::move(it->second);
    kept_.erase(it);
    return points;
  }

 private:
  const FrameSource& frames_;
  std::size_t first_, end_;
  mutable std::map<std::size_t, PointSet> kept_;
};

}  // namespace

std::string WidthCalibrationOptions::validate(const Model& model) const {
  if (frames < 1) return "need at least 1 frame";
  if (!(min_scale > 0) || !(max_scale >= min_scale)) return "need 0 < min_scale <= max_scale";
  if (!(outlier_weight >= 0 && outlier_weight < 1)) return "outlier_weight must be in [0, 1)";
  if (!(parameter_tolerance >= 0) || !std::isfinite(parameter_tolerance))
    return "parameter_tolerance must be a finite number >= 0";
  for (const std::string& name : segments)
    if (model.segment_index(name) < 0) {
      std::string names;
      for (const Segment& s : model.segments) names += (names.empty() ? "" : ", ") + s.name;
      return "'" + name + "' is not a segment of model '" + model.name + "' (its segments: " + names + ")";
    }
  return "";
}

std::vector<std::string> default_width_segments(const Model& model) {
  std::vector<std::string> out;
  for (const char* name : {"torso", "left_thigh", "right_thigh", "left_shin", "right_shin"})
    if (model.segment_index(name) >= 0) out.push_back(name);
  // A human body only: a torso and a pair of legs.
  if (out.size() != 5) out.clear();
  return out;
}

EmOptions with_width_defaults(EmOptions em, const WidthCalibrationOptions& widths, const GivenWidthEmOptions& given) {
  if (widths.segments.empty()) return em;
  if (!given.outlier_weight && widths.outlier_weight > 0 && em.outlier_weight == 0) {
    em.outlier_weight = widths.outlier_weight;
    em.estimate_outlier_weight = false;
  }
  if (!given.parameter_tolerance && widths.parameter_tolerance > 0 && em.parameter_tolerance == 0)
    em.parameter_tolerance = widths.parameter_tolerance;
  return em;
}

Model calibrate_widths(const Model& model, const FrameSource& frames, const Pose& start, const TrackOptions& options,
                       const WidthCalibrationOptions& widths, WidthCalibrationReport* report) {
  if (const std::string why = widths.validate(model); !why.empty()) throw OptionError("width calibration: " + why);
  const int n = model.num_segments();
  std::vector<char> chosen(n, 0);
  for (const std::string& name : widths.segments) chosen[model.segment_index(name)] = 1;
  WidthCalibrationReport r;
  r.ratio.assign(n, Vec3::Zero());
  r.scale.assign(n, Vec3::Ones());
  Model out = model;
  if (widths.segments.empty()) {
    if (report) *report = r;
    return out;
  }

  const auto t0 = std::chrono::steady_clock::now();
  // The hull's scatter about each segment's centre, in the segment's frame,
  // over the first fitted frames.
  std::vector<Vec3> scatter(n, Vec3::Zero());
  std::vector<double> weight(n, 0.0);
  TrackOptions first = options;
  // Within the run's range: a frame the user left out is not read.
  first.max_frames = options.max_frames > 0 ? std::min(widths.frames, options.max_frames) : widths.frames;
  first.joint_convention = {};
  const KeptFrames kept(frames, first.first_frame, first.first_frame + first.max_frames);
  track(model, kept, start, first, [&](const FrameResult& f) {
    if (f.empty) return;
    if (f.index == options.first_frame) r.first_fit = f.pose;
    const SufficientStatistics stats = e_step(model, kept.take(f.index), f.pose, options.em.threads);
    for (int i = 0; i < n; ++i) {
      if (!chosen[i]) continue;
      const ComponentStatistics& c = stats.components[i];
      const Mat3& R = f.pose.components[i].R;
      scatter[i] += (R.transpose() * c.scatter_about(f.pose.components[i].mu) * R).diagonal();
      weight[i] += c.N;
    }
    ++r.frames;
  });
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.frames == 0) {
    if (report) *report = r;
    return out;
  }

  std::vector<Vec3> pooled = scatter;
  std::vector<double> pooled_weight = weight;
  std::vector<Vec3> lambda(n);
  for (int i = 0; i < n; ++i) lambda[i] = model.segments[i].lambda;
  if (widths.symmetric)
    for (int i = 0; i < n; ++i) {
      const int j = model.segment_index(swap_side(model.segments[i].name));
      if (j < 0 || j == i || !chosen[i] || !chosen[j]) continue;
      pooled[i] = scatter[i] + scatter[j];
      pooled_weight[i] = weight[i] + weight[j];
      lambda[i] = (model.segments[i].lambda + model.segments[j].lambda) / 2;
    }
  for (int i = 0; i < n; ++i) {
    if (!chosen[i] || !(pooled_weight[i] > 0)) continue;
    Segment& seg = out.segments[i];
    const int ax = seg.shape.long_axis();
    const int u = (ax + 1) % 3, v = (ax + 2) % 3;
    for (int k = 0; k < 3; ++k) r.ratio[i][k] = std::sqrt(pooled[i][k] / pooled_weight[i] / lambda[i][k]);
    Vec3 s = Vec3::Ones();
    if (seg.shape.half_extents[u] == seg.shape.half_extents[v]) {
      s[u] = s[v] = (r.ratio[i][u] + r.ratio[i][v]) / 2;  // a round section stays round
    } else {
      s[u] = r.ratio[i][u];
      s[v] = r.ratio[i][v];
    }
    for (int k : {u, v}) {
      if (!std::isfinite(s[k])) s[k] = 1;
      s[k] = std::clamp(s[k], widths.min_scale, widths.max_scale);
      seg.shape.half_extents[k] *= s[k];
    }
    seg.lambda = seg.shape.second_moments();
    r.scale[i] = s;
  }
  out.validate();
  if (report) *report = r;
  return out;
}

std::string describe(const Model& model, const WidthCalibrationReport& report) {
  char head[128];
  std::snprintf(head, sizeof head, "segment widths calibrated to the hull over %zu fitted frames in %.2f s",
                report.frames, report.seconds);
  std::string line = std::string(head) + " (factor across the axis):";
  std::string scaled;
  char buffer[96];
  for (int i = 0; i < model.num_segments() && i < static_cast<int>(report.scale.size()); ++i) {
    const Vec3& s = report.scale[i];
    if (s == Vec3::Ones()) continue;
    const int ax = model.segments[i].shape.long_axis();
    const double a = s[(ax + 1) % 3], b = s[(ax + 2) % 3];
    if (a == b) std::snprintf(buffer, sizeof buffer, " %s %.2f", model.segments[i].name.c_str(), a);
    else std::snprintf(buffer, sizeof buffer, " %s %.2f x %.2f", model.segments[i].name.c_str(), a, b);
    scaled += buffer;
  }
  return line + (scaled.empty() ? std::string(" unchanged") : scaled);
}

}  // namespace kcgmm
