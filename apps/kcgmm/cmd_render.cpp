// kcgmm render: PNG pictures of the fitted model over the voxels (like the
// paper's fig. 9–10), by a software renderer; works headless.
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
#include <kcgmm/report/render.hpp>
#include <kcgmm/report/report.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

namespace {

struct RenderArgs {
  std::string poses, truth, frames, model, out, view = "front", size = "640x800";
  long frame = 0, every = 0;
  CLI::Option* frame_option = nullptr;
  kcgmm::RenderOptions options;
  std::string cameras, images, silhouettes;
  kcgmm::cli::FootageArgs footage;
  kcgmm::OverlayOptions overlay;
  bool no_voxels = false, no_ellipsoids = false, no_skeleton = false, quiet = false;
  double max_memory_mb = 0;
};

std::vector<kcgmm::PoseRecord> read_existing(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw kcgmm::InputError(path, "no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw kcgmm::InputError(path, "not a regular file");
  return kcgmm::read_poses(path);
}

// --cameras: the model over each camera's frames, with the IoU per camera.
void run_camera_overlays(RenderArgs& args) {
  if (args.images.empty() && args.silhouettes.empty())
    throw kcgmm::OptionError("--cameras needs --images (footage) or --silhouettes (masks), or both");
  if (args.frame_option->count() && args.every > 0) throw kcgmm::OptionError("give --frame or --every, not both");
  kcgmm::OverlayOptions options = args.overlay;
  options.sigma = args.options.sigma;
  options.ellipsoids = !args.no_ellipsoids;
  options.skeleton = !args.no_skeleton;
  const std::vector<kcgmm::PoseRecord> estimate = read_existing(args.poses);
  const kcgmm::Model model = kcgmm::model_for_poses(estimate, args.model, args.poses);
  const std::vector<kcgmm::Camera> cameras = kcgmm::read_cameras(args.cameras);
  std::vector<kcgmm::CameraFootage> footage;
  if (!args.images.empty()) footage = kcgmm::cli::footage_of(args.images, cameras, args.footage.parse());
  kcgmm::RenderSelection selection;
  if (args.frame_option->count()) selection.frame = args.frame;
  selection.every = args.every;
  kcgmm::cli::Progress progress("render", args.quiet);
  const kcgmm::OverlayReport report =
      kcgmm::render_camera_overlays(model, estimate, args.poses, cameras, footage, args.silhouettes, selection, options,
                                    args.out, [&](std::size_t done, std::size_t total) {
                                      if (total > 1) progress.update(done, total);
                                    });
  for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (args.quiet) return;
  std::printf("wrote %zu images to %s/<camera>/%s\n", report.frames.size(), args.out.c_str(),
              report.montages.empty() ? "" : (" and " + std::to_string(report.montages.size()) + " montages").c_str());
  if (!report.iou_table.empty()) {
    std::printf("IoU of the projected model (%.1f sigma) with the silhouette, per camera over %zu frames:\n",
                options.sigma, report.frames.size() / std::max<std::size_t>(1, report.cameras.size()));
    for (std::size_t c = 0; c < report.cameras.size(); ++c)
      std::printf("  %-16s mean %.3f  min %.3f\n", report.cameras[c].c_str(), report.mean_iou[c], report.min_iou[c]);
    std::printf("per frame: %s\n", report.iou_table.c_str());
  }
}

void run_render(RenderArgs& args) {
  if (!args.cameras.empty()) return run_camera_overlays(args);
  if (!args.images.empty() || !args.silhouettes.empty())
    throw kcgmm::OptionError("--images and --silhouettes draw over camera frames: they need --cameras");
  kcgmm::RenderOptions options = args.options;
  options.view = kcgmm::parse_view(args.view);
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(args.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2)
    throw kcgmm::OptionError("--size \"" + args.size + "\" is not WIDTHxHEIGHT (e.g. 640x800)");
  options.width = w;
  options.height = h;
  options.voxels = !args.no_voxels;
  options.ellipsoids = !args.no_ellipsoids;
  options.skeleton = !args.no_skeleton;
  if (const std::string why = options.validate(); !why.empty()) throw kcgmm::OptionError(why);
  if (args.frame_option->count() && args.every > 0) throw kcgmm::OptionError("give --frame or --every, not both");

  const std::vector<kcgmm::PoseRecord> estimate = read_existing(args.poses);
  const kcgmm::Model model = kcgmm::model_for_poses(estimate, args.model, args.poses);
  std::vector<kcgmm::PoseRecord> truth;
  if (!args.truth.empty()) truth = read_existing(args.truth);
  std::unique_ptr<kcgmm::FrameSource> frames;
  if (!args.frames.empty()) {
    kcgmm::FrameReadOptions read;
    kcgmm::cli::apply_max_memory(args.max_memory_mb, read);
    frames = kcgmm::open_frames(args.frames, read);
  }
  kcgmm::RenderSelection selection;
  if (args.frame_option->count()) selection.frame = args.frame;
  selection.every = args.every;
  kcgmm::cli::Progress progress("render", args.quiet);
  const auto rendered =
      kcgmm::render_poses(model, estimate, args.poses, args.truth.empty() ? nullptr : &truth, frames.get(), selection,
                          options, args.out, [&](std::size_t done, std::size_t total) {
                            if (total > 1) progress.update(done, total);
                          });
  if (args.quiet) return;
  if (rendered.size() == 1) std::printf("wrote %s\n", rendered.front().path.c_str());
  else
    std::printf("wrote %zu images to %s (frames %ld–%ld)\n", rendered.size(), args.out.c_str(), rendered.front().frame,
                rendered.back().frame);
}

void add_render(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "PNG images of the fitted model over the voxels (as the paper's fig. 9-10): shaded voxels, the fitted "
      "Gaussians as ellipsoids, the skeleton (and the truth's in green). Software rendering, no display needed. "
      "Writes DIR/frame_NNNNNN.png. With --cameras: the model (ellipsoid outlines, skeleton) over each camera's own "
      "frames (--images: <camera>/<frame>.png or <camera>.mp4; --silhouettes tinted, and the IoU of the projected "
      "model with them per camera and frame in DIR/iou.csv), DIR/<camera>/frame_NNNNNN.png. See docs/report.md.");
  cmd->add_option("--poses", args->poses, "estimated poses (JSON lines, kcgmm.pose/1)")->required();
  cmd->add_option("--frames", args->frames, "the voxel frames: a directory, a glob or one file");
  kcgmm::cli::add_max_memory_option(cmd, args->max_memory_mb);
  cmd->add_option("--truth", args->truth, "ground-truth poses: their skeleton drawn in green");
  cmd->add_option("--model", args->model, "model name or file (default: the poses' \"model\" field)");
  args->frame_option = cmd->add_option("--frame", args->frame, "render the record with this frame number");
  cmd->add_option("--every", args->every, "render every K-th record (default: every record)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out, "output directory")->required();
  cmd->add_option("--view", args->view,
                  "front, back, side (= left), right, top, bottom, or AZIMUTH,ELEVATION in degrees")
      ->capture_default_str();
  cmd->add_option("--up", args->options.up, "the world's up axis (x, y, z, -x, -y, -z)")->capture_default_str();
  cmd->add_option("--size", args->size, "image size WIDTHxHEIGHT in pixels")->capture_default_str();
  cmd->add_option("--sigma", args->options.sigma, "ellipsoids at this many standard deviations (1 or 2)")
      ->capture_default_str();
  cmd->add_option("--cameras", args->cameras, "cameras.json: draw over each camera's frames instead");
  cmd->add_option("--images", args->images, "with --cameras: footage <camera>/<frame>.png or <camera>.mp4/.avi");
  cmd->add_option("--silhouettes", args->silhouettes,
                  "with --cameras: masks <camera>/<frame>.png (k-th = frame k), tinted; gives the IoU");
  kcgmm::cli::add_footage_options(cmd, args->footage, false);
  cmd->add_option("--montage-height", args->overlay.montage_height,
                  "with --cameras: also DIR/montage/frame_NNNNNN.png, the cameras side by side at this height (px)")
      ->capture_default_str();
  cmd->add_option("--line-width", args->overlay.line_width, "with --cameras: line width in pixels (0: height/480)")
      ->capture_default_str();
  cmd->add_flag("--no-voxels", args->no_voxels, "do not draw the voxels");
  cmd->add_flag("--no-ellipsoids", args->no_ellipsoids, "do not draw the ellipsoids");
  cmd->add_flag("--no-skeleton", args->no_skeleton, "do not draw the skeleton");
  cmd->add_flag("--quiet,-q", args->quiet, "print nothing");
  cmd->callback([args] { run_render(*args); });
}

}  // namespace

KCGMM_COMMAND(render, add_render);
