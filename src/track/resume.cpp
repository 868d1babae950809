// kcgmm track --resume: the existing records checked against the run (resume.hpp).
#include "io/file_util.hpp"

#include <kcgmm/core/error.hpp>
#include <kcgmm/core/resume.hpp>

#include <algorithm>
#include <cmath>
#include <span>

namespace kcgmm {

ResumePoint check_resume(const Model& model, const FrameSource& frames, const Pose& start, const TrackOptions& options,
                         const std::vector<PoseRecord>& records, const std::string& file) {
  const std::string cannot = "cannot resume: ";
  if (records.empty())
    throw InputError(file, cannot + "the file holds no complete record (track it anew with --force)");
  for (std::size_t n = 0; n < records.size(); ++n) {
    const PoseRecord& r = records[n];
    const std::string at = cannot + "record " + std::to_string(n + 1) + " (frame " + std::to_string(r.frame) + "): ";
    if (r.model != model.name)
      throw InputError(file, at + "model '" + r.model + "', but this run tracks model '" + model.name + "'");
    const long expected = long(options.first_frame + n);
    if (r.frame != expected)
      throw InputError(file, at + "expected frame " + std::to_string(expected) + " (records must be frames " +
                                 std::to_string(options.first_frame) + ", " + std::to_string(options.first_frame + 1) +
                                 ", ... in order, as --first says)");
    if (std::size_t(r.frame) >= frames.size())
      throw InputError(file, at + "the sequence has only " + std::to_string(frames.size()) + " frames");
    const std::string source = frames.name(std::size_t(r.frame));
    if (r.source != source && !io::same_file(r.source, source))
      throw InputError(file, at + "its source is '" + r.source + "' but frame " + std::to_string(r.frame) +
                                 " of this sequence is '" + source + "'");
    if (r.segments.size() != model.segments.size())
      throw InputError(file, at + std::to_string(r.segments.size()) + " segments, the model has " +
                                 std::to_string(model.segments.size()));
  }
  // The last record, tracked again with these options.
  const PoseRecord& last = records.back();
  // From the records before it, as the run that wrote them carried them.
  const std::span<const PoseRecord> before = std::span(records).first(records.size() - 1);
  TrackOptions again = options;
  again.first_frame = std::size_t(last.frame);
  again.max_frames = 1;
  PoseRecord redo;
  track(model, frames, TrackStart(start, before, file), again,
        [&](const FrameResult& r) { redo = make_record(model, r, last.frame, options.joint_convention); });
  const std::string at = cannot + "the last record (frame " + std::to_string(last.frame) + ") ";
  if (last.points && redo.points && *last.points != *redo.points)
    throw InputError(file, at + "has " + std::to_string(*last.points) + " points, this run reads " +
                               std::to_string(*redo.points) + " from its frame (--max-points or the frames differ)");
  double worst = 0;
  for (const auto& [name, p] : redo.joints) {
    const auto it = last.joints.find(name);
    if (it == last.joints.end()) throw InputError(file, at + "has no joint '" + name + "'");
    worst = std::max(worst, (it->second - p).norm());
  }
  constexpr double kTolerance = 1e-5;  // metres
  if (!(worst <= kTolerance))
    throw InputError(file, at + "is not reproduced with these options and this model: tracked again, a joint moves " +
                               io::format_double(worst) +
                               " m (more than 1e-5 m); the run that wrote the file used "
                               "other options, another model file or other frames (track anew with --force)");
  ResumePoint point;
  point.done = records.size();
  point.next_frame = std::size_t(last.frame) + 1;
  return point;
}

}  // namespace kcgmm
