// Sequence tracking: the paper's warm start (each frame from the last estimate).
#include <cmath>
#include <kcgmm/error.hpp>
#include <kcgmm/poses.hpp>
#include <kcgmm/track.hpp>

#include <chrono>

namespace kcgmm {

std::string TrackOptions::validate() const {
  if (!std::isfinite(frame_rate) || frame_rate < 0) return "frame rate must be > 0 Hz, or 0 for unknown";
  return em.validate();
}

TrackSummary track(const Model& model, const FrameSource& frames, const Pose& start, const TrackOptions& options,
                   const FrameCallback& on_frame, const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("track options: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  TrackSummary summary;
  const std::size_t total = frames.size();
  const std::size_t first = std::min(options.first_frame, total);
  const std::size_t count = options.max_frames > 0 ? std::min(options.max_frames, total - first) : total - first;
  Pose pose = start;
  double objective_sum = 0, iteration_sum = 0;
  std::size_t fitted = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t index = first + k;
    FrameResult result;
    result.index = index;
    result.name = frames.name(index);
    const PointSet points = frames.load(index);
    result.num_points = points.size();
    if (points.empty()) {
      result.empty = true;
      result.pose = pose;
      result.report.warnings.push_back("empty frame (no voxels): previous pose carried forward");
      ++summary.empty_frames;
    } else {
      result.report = fit(model, points, pose, options.em);
      result.pose = pose;
      objective_sum += result.report.objective;
      iteration_sum += result.report.iterations;
      ++fitted;
    }
    summary.warnings += result.report.warnings.size();
    ++summary.frames;
    on_frame(result);
    if (progress) progress(k + 1, count);
  }
  if (fitted > 0) {
    summary.mean_objective = objective_sum / fitted;
    summary.mean_iterations = iteration_sum / fitted;
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

TrackSummary track_to_file(const Model& model, const FrameSource& frames, const Pose& start,
                           const TrackOptions& options, const std::string& out_path, const FrameCallback& on_frame,
                           const ProgressCallback& progress) {
  if (const std::string why = options.validate(); !why.empty()) throw OptionError("track options: " + why);
  PoseWriter writer(out_path);
  return track(
      model, frames, start, options,
      [&](const FrameResult& r) {
        PoseRecord record = make_record(model, r, static_cast<long>(r.index));
        if (options.frame_rate > 0) record.time = static_cast<double>(r.index) / options.frame_rate;
        writer.write(record);
        if (on_frame) on_frame(r);
      },
      progress);
}

}  // namespace kcgmm
