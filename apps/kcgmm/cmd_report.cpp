// kcgmm report: one self-contained HTML page about a tracked sequence (summary
// table against the paper, plots, 3-D viewer), see docs/report.md.
#include "commands.hpp"
#include "footage_options.hpp"
#include "progress.hpp"
#include "read_options.hpp"

#include <kcgmm/carve/camera.hpp>
#include <kcgmm/carve/footage.hpp>
#include <kcgmm/core/error.hpp>
#include <kcgmm/core/frames.hpp>
#include <kcgmm/core/poses.hpp>
#include <kcgmm/report/overlay.hpp>
#include <kcgmm/report/report.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

namespace {

struct ReportArgs {
  std::string poses, truth, frames, model, out;
  kcgmm::ReportOptions options;
  bool quiet = false;
  double max_memory_mb = 0;
  // The camera views (as `kcgmm render --cameras`).
  std::string cameras, images, silhouettes;
  kcgmm::cli::FootageArgs footage;
  kcgmm::CameraViewOptions views;
};

// --cameras: the model over each camera's frames, and the IoU per frame.
std::optional<kcgmm::CameraViews> camera_views(const ReportArgs& args, const kcgmm::Model& model,
                                               const std::vector<kcgmm::PoseRecord>& estimate) {
  if (args.cameras.empty()) {
    if (!args.images.empty() || !args.silhouettes.empty())
      throw kcgmm::OptionError("--images and --silhouettes are the camera views' footage: they need --cameras");
    return std::nullopt;
  }
  if (args.images.empty() && args.silhouettes.empty())
    throw kcgmm::OptionError("--cameras needs --images (footage) or --silhouettes (masks), or both");
  kcgmm::CameraViewOptions options = args.views;
  options.overlay.sigma = args.options.ellipsoid_sigma;
  if (const std::string why = options.validate(); !why.empty()) throw kcgmm::OptionError(why);
  const std::vector<kcgmm::Camera> cameras = kcgmm::read_cameras(args.cameras);
  std::vector<kcgmm::CameraFootage> footage;
  if (!args.images.empty()) footage = kcgmm::cli::footage_of(args.images, cameras, args.footage.parse());
  kcgmm::cli::Progress progress("report: camera views", args.quiet || estimate.size() <= 20);
  kcgmm::CameraViews views =
      kcgmm::camera_views(model, estimate, args.poses, cameras, footage, args.silhouettes, options,
                          [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  for (const std::string& w : views.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return views;
}

std::vector<kcgmm::PoseRecord> read_existing(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw kcgmm::InputError(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw kcgmm::InputError(path, "not a regular file");
  return kcgmm::read_poses(path);
}

void run_report(const ReportArgs& args) {
  if (const std::string why = args.options.validate(); !why.empty()) throw kcgmm::OptionError(why);
  const auto start = std::chrono::steady_clock::now();
  kcgmm::ReportInputs inputs;
  kcgmm::cli::refuse_output_over_input(args.out, args.poses);
  kcgmm::cli::refuse_output_over_input(args.out, args.truth);
  inputs.estimate = read_existing(args.poses);
  inputs.poses_name = args.poses;
  const kcgmm::Model model = kcgmm::model_for_poses(inputs.estimate, args.model, args.poses);
  inputs.model = &model;
  const std::optional<kcgmm::CameraViews> views = camera_views(args, model, inputs.estimate);
  if (views) inputs.camera_views = &*views;
  if (!args.truth.empty()) {
    inputs.truth = read_existing(args.truth);
    inputs.truth_name = args.truth;
  }
  std::unique_ptr<kcgmm::FrameSource> frames;
  if (!args.frames.empty()) {
    kcgmm::FrameReadOptions read;
    kcgmm::cli::apply_max_memory(args.max_memory_mb, read);
    frames = kcgmm::open_frames(args.frames, read);
    inputs.frames = frames.get();
    inputs.frames_name = args.frames;
  }
  kcgmm::cli::Progress progress("report: voxels", args.quiet || !frames || frames->size() <= 100);
  const kcgmm::ReportSummary s = kcgmm::write_report(
      inputs, args.options, args.out, [&](std::size_t done, std::size_t total) { progress.update(done, total); });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (args.quiet) return;
  std::printf("wrote %s: %.1f MB (voxels %.2f MB), %zu frames", args.out.c_str(), double(s.bytes) / 1e6,
              double(s.voxel_bytes) / 1e6, s.frames);
  if (frames)
    std::printf(", %zu with voxels (%zu read, %zu shown)", s.frames_with_voxels, s.voxels_read, s.voxels_shown);
  if (views)
    std::printf(", camera views of %zu cameras (%zu pictures each, %.2f MB)", views->cameras.size(),
                views->picture_records.size(), double(s.camera_bytes) / 1e6);
  std::printf(", %.1f s\n", seconds);
  if (s.records_without_frame)
    std::printf("note: %zu records matched no frame file in %s\n", s.records_without_frame, args.frames.c_str());
  if (s.evaluation) {
    const kcgmm::EvalReport& r = *s.evaluation;
    std::printf("joint error: mean %.2f cm, RMS %.2f cm, 95th %.2f cm over %zu frames", 100 * r.joint_error.mean,
                100 * r.joint_error.rms, 100 * r.joint_error.p95, r.frames.evaluated.size());
    if (r.relative_joint_error)
      std::printf("; relative to %s: mean %.2f cm", r.relative_to.c_str(), 100 * r.relative_joint_error->mean);
    std::printf("; %zu lost\n", r.lost_frames.size());
  }
  if (views && !args.silhouettes.empty()) {
    std::printf("IoU of the projected model (%.1f sigma) with the silhouette, per camera over %zu frames:\n",
                args.options.ellipsoid_sigma, views->frames.size());
    for (std::size_t c = 0; c < views->cameras.size(); ++c) {
      double sum = 0, least = 1;
      std::size_t n = 0;
      for (const double v : views->iou[c])
        if (std::isfinite(v)) sum += v, least = std::min(least, v), ++n;
      std::printf("  %-16s mean %.3f  min %.3f  (%zu frames)\n", views->cameras[c].c_str(), n ? sum / double(n) : 0.0,
                  n ? least : 0.0, n);
    }
  }
}

void add_report(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "One self-contained HTML page (no network needed to open it) about a tracked sequence: the summary table "
      "beside the paper's numbers, error over time, histograms, per-joint and per-segment statistics, tracking "
      "diagnostics, and a 3-D viewer of voxels, fitted ellipsoids, skeleton and truth with a frame slider. "
      "See docs/report.md.");
  cmd->add_option("--poses", args->poses, "estimated poses (JSON lines, kcgmm.pose/1), e.g. from kcgmm track")
      ->required();
  cmd->add_option("--truth", args->truth, "ground-truth poses (JSON lines): adds the error statistics and plots");
  cmd->add_option("--frames", args->frames, "the voxel frames: a directory, a glob or one file (shown in the viewer)");
  kcgmm::cli::add_max_memory_option(cmd, args->max_memory_mb);
  cmd->add_option("--model", args->model, "model name or file (default: the poses' \"model\" field)");
  cmd->add_option("--out", args->out, "the HTML file to write")->required();
  cmd->add_option("--title", args->options.title, "page title (default: from the poses file name)");
  cmd->add_option("--relative-to", args->options.relative_to, kcgmm::cli::kRelativeToHelp)->capture_default_str();
  cmd->add_option("--skip", args->options.skip, "leave out the first N frames in common from the statistics");
  cmd->add_option("--lost-threshold", args->options.lost_threshold,
                  "a frame whose mean joint error exceeds this is lost (m)")
      ->capture_default_str();
  cmd->add_option("--max-voxels", args->options.max_voxels_per_frame,
                  "display cap of voxels per frame after hidden ones are dropped (coarser grid above it; 0: no cap)")
      ->capture_default_str();
  cmd->add_option("--up", args->options.up, "the world's up axis for the viewer (x, y, z, -x, -y, -z)")
      ->capture_default_str();
  cmd->add_option("--sigma", args->options.ellipsoid_sigma, "initial ellipsoid size in the viewer: 1 or 2 (σ)")
      ->capture_default_str();
  cmd->add_option("--cameras", args->cameras,
                  "cameras.json: adds the camera views (the model over each camera's frames, IoU per frame)");
  cmd->add_option("--images", args->images, "with --cameras: footage <camera>/<frame>.png or <camera>.mp4/.avi");
  cmd->add_option("--silhouettes", args->silhouettes,
                  "with --cameras: masks <camera>/<frame>.png (k-th = frame k): tinted, and the IoU per frame");
  kcgmm::cli::add_footage_options(cmd, args->footage, false);
  cmd->add_option("--camera-every", args->views.every, "with --cameras: embed a picture of every N-th frame")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--camera-height", args->views.height, "with --cameras: picture height in pixels")
      ->capture_default_str();
  cmd->add_option("--camera-quality", args->views.jpeg_quality, "with --cameras: JPEG quality, 1-100")
      ->capture_default_str();
  cmd->add_flag("--quiet,-q", args->quiet, "print nothing");
  cmd->callback([args] { run_report(*args); });
}

}  // namespace

KCGMM_COMMAND(report, add_report);
