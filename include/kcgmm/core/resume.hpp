// Continuing an interrupted tracking run (kcgmm track --resume).
//
// The poses file is the only record of the run, so it is checked against the
// run about to continue it before anything is appended: every record is of this
// model (its name and segments), the records are frames first_frame, first+1,
// ... in order, each record's source is the frame file the sequence has at that
// index, and the last record is tracked again, continuing after the records
// before it (TrackStart of track.hpp: motion prediction's history and
// recovery's state rebuilt from them), with these options: its point count
// must be the same and its joints within 10 µm, which catches a different
// model file, --max-points, voxel size, M-step, tolerance or prior. Then
// tracking resumes after the last record: TrackStart(start, records), with
// first_frame = next_frame.
#pragma once

#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/track.hpp>

#include <string>
#include <vector>

namespace kcgmm {

struct ResumePoint {
  std::size_t done = 0;        // records already in the file
  std::size_t next_frame = 0;  // index of the first frame still to track
};

// Throws InputError(file, ...) saying what does not match.
ResumePoint check_resume(const Model& model, const FrameSource& frames, const Pose& start, const TrackOptions& options,
                         const std::vector<PoseRecord>& records, const std::string& file);

}  // namespace kcgmm
