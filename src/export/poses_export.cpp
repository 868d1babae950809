// The poses format: a poses file back as kcgmm.pose/1 records, low-passed when
// asked (export.hpp, "poses").
#include "export/export_internal.hpp"

#include <kcgmm/core/model.hpp>

#include <cstddef>
#include <optional>
#include <ostream>

namespace kcgmm::exporting {

void write_poses_text(std::ostream& out, const PoseSequence& sequence, const Timeline& timeline,
                      const std::optional<Butterworth>& filter, const std::string& description) {
  // With the filter: the records' own joints (a user's convention included)
  // and the segments' poses as trajectories, low-passed. Without it the
  // records are written as read.
  MarkerTrajectories m;
  if (filter) {
    m = marker_trajectories(sequence, timeline);
    lowpass_markers(m, *filter);
    lowpass_segments(m, *filter);
  }
  // A file filtered before says so first: "A; then B".
  const auto described = [&](const std::string& before) {
    return before.empty() ? description : before + "; then " + description;
  };
  // The pose the next empty frame carries: the last written record's.
  std::optional<PoseRecord> last;
  for (std::size_t i = 0; i < sequence.records.size(); ++i) {
    PoseRecord r = sequence.records[i];
    const std::size_t row = static_cast<std::size_t>(r.frame - timeline.first_frame);
    r.time = timeline.time(row);
    const bool measured = timeline.record[row] == static_cast<int>(i);
    if (measured && filter) {
      for (std::size_t k = 0; k < m.names.size(); ++k) r.joints[m.names[k]] = m.positions[row][k];
      for (std::size_t k = 0; k < m.segments.size(); ++k)
        r.segments[m.segments[k]] = SegmentRecord{m.segment_centers[row][k], m.segment_rotations[row][k]};
      r.filter = described(r.filter);
    } else if (!measured && filter && last) {
      // An empty frame carries the pose before it: now the filtered one.
      r.joints = last->joints;
      r.segments = last->segments;
      r.filter = last->filter;
    }
    out << to_json_line(r) << '\n';
    if (measured || last) last = std::move(r);
  }
}

}  // namespace kcgmm::exporting
