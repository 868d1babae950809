// Tracking a sequence: each frame's EM starts from the previous frame's estimate
// (the paper's warm start), results are handed out frame by frame.
#pragma once

#include <kcgmm/fit.hpp>

#include <cstddef>
#include <functional>
#include <memory>
#include <string>

namespace kcgmm {

// A sequence of frames read lazily, one at a time (memory does not grow with
// the sequence's length).
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual std::size_t size() const = 0;
  // The frame's name for messages (usually its file path).
  virtual std::string name(std::size_t index) const = 0;
  // Reads frame `index`; throws InputError for a missing or malformed frame.
  virtual PointSet load(std::size_t index) const = 0;
};

struct TrackOptions {
  EmOptions em;
  std::size_t first_frame = 0;
  std::size_t max_frames = 0;  // 0: all
  // Capture rate (Hz): track_to_file gives each record "time" = index /
  // frame_rate (poses.hpp). 0: unknown, no time.
  double frame_rate = 0;
  std::string validate() const;
};

struct FrameResult {
  std::size_t index = 0;     // position in the source
  std::string name;
  Pose pose;
  EmReport report;
  bool empty = false;        // no voxels: previous pose carried forward
  std::size_t num_points = 0;
};

struct TrackSummary {
  std::size_t frames = 0;
  std::size_t empty_frames = 0;
  std::size_t warnings = 0;
  double mean_objective = 0;
  double mean_iterations = 0;
  double seconds = 0;
};

using FrameCallback = std::function<void(const FrameResult&)>;
// Called after each frame with (frames done, frames total).
using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;

// Tracks from `start`; `on_frame` is called as soon as each frame is done (the
// caller streams it to disk). A frame that fails to load throws InputError
// after every earlier frame has been handed out.
TrackSummary track(const Model& model, const FrameSource& frames, const Pose& start, const TrackOptions& options,
                   const FrameCallback& on_frame, const ProgressCallback& progress = {});

// track() with every frame's record (make_record of poses.hpp) appended to the
// JSON-lines file `out_path` as soon as the frame is done, and flushed, so an
// interrupted run keeps every finished frame. The file is created (emptied)
// before the first frame; `on_frame`, when given, is called after the frame's
// line is written. What `kcgmm track`, `pipeline` and `batch` write.
TrackSummary track_to_file(const Model& model, const FrameSource& frames, const Pose& start,
                           const TrackOptions& options, const std::string& out_path,
                           const FrameCallback& on_frame = {}, const ProgressCallback& progress = {});

}  // namespace kcgmm
