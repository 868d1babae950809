// The report: one self-contained HTML page about a tracked sequence.
//
// write_report() gathers a poses file's estimates, the ground truth when there
// is one, the voxel frames and the model into one HTML file that needs no
// network when opened: the front-end (three.js, Chart.js and fflate, bundled
// from web/ at build time) and every style are inlined, the data is embedded.
// The page holds
//   - the summary table: with truth, the paper's five statistics (mean, RMS,
//     median, mode, 95th, fig. 4–6) of the joint, segment-centre and angle
//     errors and, when a reference joint is set, the HumanEva table (mean, RMS,
//     95th, relative and absolute, table 1), beside the paper's own numbers
//     where the model is the paper's (hand: 0.33 cm centre, 8.51° angle,
//     0.5 cm joint mean absolute error; body: table 1's S2 and S4 rows);
//   - error over time (fig. 7–8), histograms (fig. 4), per-joint and
//     per-segment statistics (fig. 5–6), tracking diagnostics over time;
//   - a 3-D viewer: voxels, the fitted Gaussians as ellipsoids (1σ or 2σ),
//     skeleton, truth; frame slider, play/pause, orbit camera, click a joint.
// Every statistic comes from evaluate() (eval.hpp); the report adds only the
// per-frame, per-joint distances the viewer and the histograms need, with the
// same definitions.
//
// Camera views (with ReportInputs.camera_views): a section with each camera's
// picture of the nearest pictured frame at or before the slider's, the model
// drawn over it, and the IoU per camera over the frames as a plot and in the
// summary table (mean, min, the frame of the min). Pictures are JPEG, base64.
//
// Size: every pose of every frame is kept. Voxels are for display only: each
// frame keeps its surface voxels (a voxel with all six face neighbours
// occupied cannot be seen), and a frame whose surface still has more than
// max_voxels_per_frame voxels is shown on a coarser grid (cell doubled until
// it fits). Voxels are stored as zlib-compressed, delta-coded sorted grid
// indices in base64, decoded in the page one frame at a time.
#pragma once

#include <kcgmm/core/eval.hpp>
#include <kcgmm/core/model.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/core/progress.hpp>
#include <kcgmm/core/track.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace kcgmm {

struct CameraViews;  // overlay.hpp

struct ReportOptions {
  std::string title;  // empty: from the poses file's name
  // Reference joint of the relative error (table 1's torso point). "auto":
  // "pelvis" when the model has it and every truth and estimate frame has it;
  // "": absolute error only; a name: that joint (every evaluated frame needs it).
  std::string relative_to = "auto";
  double lost_threshold = 0.15;  // m, as EvalOptions
  long skip = 0;                 // as EvalOptions: first common frames left out
  // Display cap of voxels per frame (after removing hidden interior voxels).
  std::size_t max_voxels_per_frame = 8000;
  // The world's up axis for the viewer's camera: "x", "y", "z", "-x", "-y", "-z".
  std::string up = "z";
  double ellipsoid_sigma = 2.0;  // the viewer's initial ellipsoid size, 1 or 2 (σ)

  // Empty when valid, else the reason (names the field).
  std::string validate() const;
};

struct ReportInputs {
  const Model* model = nullptr;
  std::vector<PoseRecord> estimate;
  std::optional<std::vector<PoseRecord>> truth;
  const FrameSource* frames = nullptr;  // optional
  // Optional: the model over each camera's frames (overlay.hpp: camera_views,
  // computed from these records): the page's "Camera views" section, its
  // pictures following the frame slider, and the IoU per camera and frame.
  const CameraViews* camera_views = nullptr;
  // Shown in the page and used in messages.
  std::string poses_name, truth_name, frames_name;
};

struct ReportSummary {
  std::size_t frames = 0;  // estimate records
  std::size_t frames_with_voxels = 0;
  std::size_t records_without_frame = 0;  // records no frame file was matched to
  std::size_t voxels_read = 0;            // all frames, before display reduction
  std::size_t voxels_shown = 0;           // all frames, as embedded
  std::size_t bytes = 0;                  // size of the HTML file
  std::size_t voxel_bytes = 0;            // of which voxel data (base64)
  std::size_t camera_bytes = 0;           // of which camera pictures (base64 JPEG)
  std::optional<EvalReport> evaluation;   // with truth
  std::string relative_to;                // the reference joint used ("" none)
};

// Called after each frame's voxels are encoded with (done, total).

// Writes the page to `out_path` (through `out_path`.tmp, renamed at the end).
// Throws OptionError for invalid options; InputError naming the file for an
// estimate without records, a frame number twice, a record missing one of
// the model's segments, a record of another model, a frame that fails to
// load, and whatever evaluate() rejects; kcgmm::Error when this build has no
// front-end (report_frontend_available() is false).
ReportSummary write_report(const ReportInputs& inputs, const ReportOptions& options, const std::string& out_path,
                           const ProgressCallback& progress = {});

// Whether the front-end bundle was embedded at build time.
bool report_frontend_available();

// The model a poses file was made with: `override_name` when not empty, else
// the "model" field every record shares (resolve_model). Throws InputError
// naming `file` when records disagree or none names a model.
Model model_for_poses(const std::vector<PoseRecord>& records, const std::string& override_name,
                      const std::string& file);

// Index in `frames` of each record's frame file, -1 where none: the frame whose
// file name (without directories) equals the record's "source" file name; for
// a record without a source, the frame at position record.frame.
std::vector<long> match_frame_files(const std::vector<PoseRecord>& records, const FrameSource& frames);

}  // namespace kcgmm
